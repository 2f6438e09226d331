// `crater fetch`: downloads a result file through DownloadResult into FILE.part, resuming
// from the bytes a broken earlier download left there, checks the SHA-256 the server sends
// with the last chunk against the whole file, and only then renames it to FILE.
#pragma once

#include <string>

#include "session.hpp"

namespace crater_cli {

struct Downloaded {
  std::uint64_t bytes = 0;    // the file's size
  std::uint64_t resumed = 0;  // bytes already there from an earlier attempt
  std::string sha256;
};

// Throws CliError: 7 when the server went away (FILE.part is kept: run it again to resume),
// 1 with "SHA-256 mismatch" when the bytes are not the server's (FILE.part is removed).
Downloaded download(Session& s, const std::string& job_id,
                    crater::v1::DownloadResultRequest::File file, const std::string& out);

}  // namespace crater_cli
