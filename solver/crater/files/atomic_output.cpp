#include "crater/files/atomic_output.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>

namespace crater::io {
namespace {

// fsync(2) on a path; for a directory this makes the rename itself durable.
bool sync_path(const std::filesystem::path& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}

}  // namespace

AtomicOutput::AtomicOutput(std::filesystem::path final_path) : final_path_(std::move(final_path)) {
  temporary_path_ = final_path_;
  temporary_path_ += ".tmp";
}

AtomicOutput::~AtomicOutput() {
  if (committed_) return;
  std::error_code ignored;
  std::filesystem::remove(temporary_path_, ignored);
}

void AtomicOutput::commit() {
  if (!sync_path(temporary_path_, O_RDONLY)) {
    throw std::runtime_error("cannot sync '" + temporary_path_.string() +
                             "': " + std::strerror(errno));
  }
  std::error_code error;
  std::filesystem::rename(temporary_path_, final_path_, error);
  if (error) {
    throw std::runtime_error("cannot rename '" + temporary_path_.string() + "' to '" +
                             final_path_.string() + "': " + error.message());
  }
  committed_ = true;
  // Best effort: some file systems refuse fsync on directories, and the data is complete.
  const std::filesystem::path directory =
      final_path_.has_parent_path() ? final_path_.parent_path() : std::filesystem::path(".");
  (void)sync_path(directory, O_RDONLY | O_DIRECTORY);
}

}  // namespace crater::io
