// SHA-256 of a whole file (sha256.hpp), read in 1 MiB pieces: the checksum a prepared bed's
// description records when the bed is written, and checks before the bed is used again
// (spec/bed_cache_check.hpp); craterd takes result.h5's the same way when a job ends.
#pragma once

#include <filesystem>
#include <string>

namespace crater::io {

// 64 lowercase hex digits. Throws std::runtime_error naming the file when it cannot be read.
std::string file_sha256(const std::filesystem::path& path);

}  // namespace crater::io
