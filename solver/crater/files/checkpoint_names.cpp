#include "crater/files/checkpoint_names.hpp"

#include <algorithm>
#include <cstdio>
#include <functional>
#include <system_error>

namespace crater::io {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> files_named(const fs::path& directory, const std::string& prefix) {
  std::vector<fs::path> files;
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(directory, error)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) == 0 && entry.path().extension() == ".h5") {
      files.push_back(entry.path());
    }
  }
  // The step is zero-padded: the names sort as the steps do.
  std::sort(files.begin(), files.end(), std::greater<>());
  return files;
}

}  // namespace

std::string checkpoint_file_name(std::int64_t step, bool bed) {
  char name[64];
  std::snprintf(name, sizeof name, "%s%012lld.h5", bed ? kBedCheckpointPrefix : kCheckpointPrefix,
                static_cast<long long>(step));
  return name;
}

std::vector<fs::path> checkpoint_files(const fs::path& directory) {
  return files_named(directory, kCheckpointPrefix);
}

std::vector<fs::path> bed_checkpoint_files(const fs::path& directory) {
  return files_named(directory, kBedCheckpointPrefix);
}

void remove_files(const std::vector<fs::path>& files, std::size_t from) {
  for (std::size_t k = from; k < files.size(); ++k) {
    std::error_code ignored;
    fs::remove(files[k], ignored);
  }
}

void remove_checkpoints(const fs::path& directory) {
  remove_files(checkpoint_files(directory));
  remove_files(bed_checkpoint_files(directory));
}

}  // namespace crater::io
