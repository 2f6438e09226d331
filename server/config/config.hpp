// Loading and checking craterd's config file (protobuf text format of crater.server.Config, server/craterd_config.proto).
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

#include "server/config/craterd_config.pb.h"

namespace craterd {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Parses the text, fills every default, resolves relative paths against base_dir and checks
// the values (users unique, tokens long enough, counts positive). Throws ConfigError naming
// the field. executable_dir locates the default crater-solve (build/server → build/solver).
crater::server::Config ParseConfig(const std::string& text, const std::filesystem::path& base_dir,
                                   const std::filesystem::path& executable_dir);

// ParseConfig on a file; base_dir is the file's directory.
crater::server::Config LoadConfigFile(const std::filesystem::path& path,
                                      const std::filesystem::path& executable_dir);

}  // namespace craterd
