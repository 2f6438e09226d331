// Write-then-rename for result and bed files: data goes to "<path>.tmp" and is renamed onto
// the final name only after it was completely written and synced, so a reader (the server
// streaming results, an impact loading a bed) never sees a half-written file under the real
// name, even after a crash.
#pragma once

#include <filesystem>

namespace crater::io {

class AtomicOutput {
 public:
  explicit AtomicOutput(std::filesystem::path final_path);
  // Removes the temporary file unless commit() succeeded.
  ~AtomicOutput();
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  const std::filesystem::path& temporary_path() const { return temporary_path_; }
  const std::filesystem::path& final_path() const { return final_path_; }

  // Flushes the temporary file to disk and renames it onto the final path (replacing an
  // older file of that name). Throws std::runtime_error on failure.
  void commit();

 private:
  std::filesystem::path final_path_;
  std::filesystem::path temporary_path_;
  bool committed_ = false;
};

}  // namespace crater::io
