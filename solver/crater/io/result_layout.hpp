// What of a RunResult goes into the result file, decided once and shared by the H5MD writer
// and the XDMF sidecar, so the sidecar references only datasets the file really holds.
// Inconsistent parts (series of unequal lengths, frames with another grain count) are left
// out with a warning instead of failing the whole result: a run's other fields stay usable.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "crater/state/run_result.hpp"

namespace crater::io {

// One written grain frame. Grains are stored in the order of the first written frame, so
// `id` and `radius` are time-independent; a frame listing the same grains in another order
// is permuted on writing.
struct GrainFrame {
  std::size_t snapshot = 0;        // index into RunResult::snapshots
  std::vector<std::size_t> order;  // order[k]: the snapshot's index of grain k; empty: same order
};

struct ResultLayout {
  std::vector<GrainFrame> grain_frames;
  std::size_t grains = 0;           // N of every written frame
  bool kinematics = false;          // /observables/projectile/*
  bool temperature = false;         // /observables/granular_temperature_slice/value
  bool temperature_counts = false;  // .../grain_count
  bool height_initial = false;      // /observables/height_map/initial
  bool height_final = false;
  bool crater_profile = false;
  std::vector<std::string> snapshot_warnings;  // frames left out, and why
  std::vector<std::string> warnings;           // everything left out (includes the above)
};

ResultLayout plan_result_layout(const RunResult& result);

}  // namespace crater::io
