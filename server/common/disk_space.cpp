#include "server/common/disk_space.hpp"

#include <fcntl.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cstdio>
#include <limits>

namespace craterd {

namespace fs = std::filesystem;

DiskSpace::DiskSpace(fs::path dir, std::uint64_t min_free, std::uint64_t reserve)
    : dir_(std::move(dir)),
      reserve_file_(dir_ / "disk-reserve"),
      min_free_(min_free),
      reserve_(reserve) {}

std::uint64_t DiskSpace::Free() const {
  struct statvfs s {};
  if (::statvfs(dir_.c_str(), &s) != 0) return std::numeric_limits<std::uint64_t>::max();
  return static_cast<std::uint64_t>(s.f_bavail) * s.f_frsize;
}

bool DiskSpace::Low() const {
  std::error_code error;
  return Free() < min_free_ + (fs::exists(reserve_file_, error) ? 0 : reserve_);
}

std::string DiskSpace::Describe() const {
  const auto mb = [](std::uint64_t bytes) { return static_cast<double>(bytes) / (1 << 20); };
  char numbers[160];
  std::snprintf(numbers, sizeof numbers,
                " has %.1f MB free, under min_free_disk_mb (%.0f MB) and the %.0f MB reserve",
                mb(Free()), mb(min_free_), mb(reserve_));
  return "the disk of data_dir " + dir_.string() + numbers;
}

bool DiskSpace::Release() {
  std::lock_guard lock(mutex_);
  std::error_code error;
  return fs::remove(reserve_file_, error);
}

void DiskSpace::Replenish() {
  std::lock_guard lock(mutex_);
  std::error_code error;
  if (reserve_ == 0 || fs::exists(reserve_file_, error) || Free() < min_free_ + reserve_) return;
  const fs::path part = reserve_file_.string() + ".part";
  const int fd = ::open(part.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) return;
  const bool made = ::posix_fallocate(fd, 0, static_cast<off_t>(reserve_)) == 0;
  ::close(fd);
  if (made) fs::rename(part, reserve_file_, error);
  if (!made || error) fs::remove(part, error);
}

}  // namespace craterd
