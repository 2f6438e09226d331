// A checkpoint of a running impact or bed preparation (bed_checkpoint.hpp; docs/engine.md,
// "Checkpoints"): everything the run needs to go on as if it had never stopped, taken right
// after a step that rebuilt the neighbour lists. The grains and the pair histories are kept rank by
// rank, each rank's grains in its own storage order, so that a resume on the same rank count
// rebuilds the very lists, ghosts and summation orders of the uninterrupted run; on another rank
// count the grains are shared out by position like a prepared bed's. io/checkpoint_file.hpp writes
// and reads it.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "crater/state/particles.hpp"
#include "crater/state/prepared_bed.hpp"

namespace crater {

struct ImpactCheckpoint {
  // "impact", or the stage of a bed preparation (bed_checkpoint.hpp), whose run_state is a
  // BedRunState's.
  std::string phase = "impact";
  std::string spec_json;  // the scene, verbatim: crater-solve --resume runs it again
  int ranks = 1;
  std::int64_t step = 0;                    // impact steps done
  double time = 0.0;                        // simulated time since first touch (s)
  Particles grains;                         // every rank's owned grains, rank 0's first
  std::vector<std::int64_t> rank_grains;    // how many of them each rank owned
  std::vector<PairContactRecord> contacts;  // each rank's touching pairs, rank by rank
  std::vector<std::int64_t> rank_contacts;
  // Quiescence counts per rank (grain-steps, of which awake): awake_fraction's sums.
  std::vector<std::int64_t> rank_grain_steps, rank_awake_steps;
  // The rest, the same on every rank: counters, projectile, observers and the partial result
  // (impact_checkpoint.cpp packs it; the layout is versioned by the checkpoint format).
  std::vector<char> run_state;
};

// Where a running impact sends its checkpoints: every `interval` wall seconds (at the next
// list rebuild) and once more when a stop signal arrives; `save` is called on rank 0 only,
// with the checkpoint complete. interval 0 or no `save`: no checkpoints (a stop signal then
// ends the run at once).
struct CheckpointSink {
  double interval = 0.0;
  // Writes a gathered checkpoint (on the root rank); gather_seconds is what collecting it from
  // the ranks took, reported with the write's own time.
  std::function<void(const ImpactCheckpoint&, double gather_seconds)> save;
  bool enabled() const { return interval > 0.0 && save != nullptr; }
};

}  // namespace crater
