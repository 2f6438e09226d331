// A checkpoint of a bed being prepared (docs/engine.md, "Checkpoints"): the same file and the
// same Simulation state as an impact's (checkpoint.hpp: the grains and histories rank by rank,
// taken right after a list rebuild), with the preparation's own state in run_state: the stage it
// is in, where that stage's loop stands, the report so far and the inserted count. A resume on
// the same rank count continues the preparation to the last bit; on another rank count the
// grains are shared out by position and the bed differs by round-off.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "crater/simulation/simulation.hpp"
#include "crater/state/checkpoint.hpp"

namespace crater {

// The stages of bed_preparation.cpp that take steps, in their order.
enum class BedStage : std::int32_t {
  settle = 0,        // falling and settling with the settling friction, until calm
  relax = 1,         // the true friction restored
  trim_relax = 2,    // trimmed, relaxing again
  stiffen = 3,       // a bed settled softer, its moduli raised stage by stage
  stiffen_calm = 4,  // at the true moduli, until calm
};
const char* bed_stage_name(BedStage stage);  // the checkpoint file's /phase

// What the caller keeps in each checkpoint to resume the run around the preparation:
// crater-solve's bed hash (a checkpoint of another scene's bed is refused), where the bed goes
// and whether the run stops there.
struct BedCheckpointLabel {
  std::string bed_hash;
  std::string bed_file;
  bool bed_only = false;
};

// Where a preparation sends its checkpoints (the impact's rules: every sink.interval wall
// seconds at the next list rebuild, and on a stop signal, after which it throws RunStopped).
struct BedCheckpoints {
  CheckpointSink sink;
  BedCheckpointLabel label;
};

struct BedRunState {
  std::string engine_version = CRATER_VERSION;  // the byte layout and the stages are its own
  BedCheckpointLabel label;
  BedStage stage = BedStage::settle;
  SimulationCounters counters;  // the quiescence counts travel per rank, not in here
  double bottom_height = 0.0;
  std::int64_t inserted = 0;
  // The report so far (BedPreparationReport's fields; wall_seconds the time spent so far).
  double settle_time = 0.0;
  bool settled = false;
  double trim_height = 0.0;
  std::int64_t trimmed_grains = 0;
  std::int64_t steps = 0;
  double wall_seconds = 0.0;
  std::vector<std::string> warnings;
  // The stage's loop: a calm loop's start and threshold, the step its running block (or the
  // stage's relaxation) ends at, the stiffening stage, and the soft bed's simulated time.
  double stage_start = 0.0;
  double calm_threshold = 0.0;
  std::int64_t stage_end = 0;
  std::int32_t stiffen_stage = 0;
  double soft_settled_time = 0.0;
};

std::vector<char> pack_bed_state(const BedRunState& state);
// Throws std::runtime_error when the bytes end early or run over.
BedRunState unpack_bed_state(const std::vector<char>& bytes);

// Collective: the checkpoint of the preparation's simulation, complete on rank 0; its step and
// time count from the preparation's start (the stiffening's simulation starts again at 0).
ImpactCheckpoint gather_bed_checkpoint(const Simulation& sim, const BedRunState& state,
                                       const std::string& spec_json);

}  // namespace crater
