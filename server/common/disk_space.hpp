// Room on the data directory's disk (issue 32). While fewer than `min_free` bytes are free no
// queued job is started and no submission is accepted, saying why. A reserve file of `reserve`
// bytes (data_dir/disk-reserve), made while there is room, is deleted when one of the daemon's
// own writes fails on a full disk, so that it can still record how the job that filled the disk
// ended; until it can be made again the disk counts as low.
#pragma once

#include <cstdint>
#include <filesystem>
#include <mutex>
#include <string>

namespace craterd {

class DiskSpace {
 public:
  DiskSpace(std::filesystem::path dir, std::uint64_t min_free, std::uint64_t reserve);

  // Bytes an unprivileged writer may still use on the directory's filesystem.
  std::uint64_t Free() const;
  // Under min_free, or under min_free and the reserve while the reserve file is missing.
  bool Low() const;
  // "the disk of data_dir DIR has 0.4 MB free, under min_free_disk_mb (1 MB) ...".
  std::string Describe() const;
  // Deletes the reserve file if it is there; whether it did.
  bool Release();
  // Makes the reserve file when it is missing and there is room for it above min_free.
  void Replenish();

 private:
  std::filesystem::path dir_, reserve_file_;
  std::uint64_t min_free_, reserve_;
  std::mutex mutex_;
};

}  // namespace craterd
