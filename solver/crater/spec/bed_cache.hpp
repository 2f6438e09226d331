// The prepared-bed cache: one directory shared by every job whose scenes have the same bed spec
// (bed_spec_hash, spec_adapter.hpp). It holds <hash>.h5, the bed (written atomically by the first
// crater-solve that needs it, so an existing file is complete), and <hash>.json beside it, what
// the bed is (crater.v1.BedInfo) for listings that do not read HDF5. The solver, the daemon's
// scheduler, launchers and bed catalogue and the tests name the files through these two.
#pragma once

#include <filesystem>
#include <string>

namespace crater {

inline std::filesystem::path cached_bed_file(const std::filesystem::path& cache,
                                             const std::string& bed_hash) {
  return cache / (bed_hash + ".h5");
}

inline std::filesystem::path cached_bed_info_file(const std::filesystem::path& cache,
                                                  const std::string& bed_hash) {
  return cache / (bed_hash + ".json");
}

}  // namespace crater
