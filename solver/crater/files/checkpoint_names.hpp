// The names of checkpoint files (checkpoint_file.hpp: checkpoint-<step, 12 digits>.h5 for an
// impact, bed-checkpoint-<step>.h5 for a bed preparation), listed and removed without opening
// them: what craterd needs to see whether a job can resume, kept apart from the HDF5 reader and
// writer so that craterd links no HDF5 (DESIGN.md: the parallel HDF5 build is not thread-safe).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace crater::io {

inline constexpr const char* kCheckpointPrefix = "checkpoint-";
inline constexpr const char* kBedCheckpointPrefix = "bed-checkpoint-";

// "checkpoint-000000012345.h5", or "bed-checkpoint-…" for a bed preparation's.
std::string checkpoint_file_name(std::int64_t step, bool bed);

// The impact's checkpoint files in `directory`, newest (highest step) first; the bed
// preparation's. An unreadable directory has none.
std::vector<std::filesystem::path> checkpoint_files(const std::filesystem::path& directory);
std::vector<std::filesystem::path> bed_checkpoint_files(const std::filesystem::path& directory);

// Removes files[from], files[from + 1], …; a file that cannot go only costs space.
void remove_files(const std::vector<std::filesystem::path>& files, std::size_t from = 0);

// Removes the checkpoint files of both kinds (once the run's results, or its bed, are written).
void remove_checkpoints(const std::filesystem::path& directory);

}  // namespace crater::io
