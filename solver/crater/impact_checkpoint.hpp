// A running impact's state for its checkpoints (checkpoint.hpp): what the run holds beyond the
// grains, their histories and the quiescence counts, packed into run_state, and the gathering
// and sharing out of a checkpoint over the ranks.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "crater/diagnostics/projectile_probe.hpp"
#include "crater/parallel/domain_decomposition.hpp"
#include "crater/simulation/simulation.hpp"
#include "crater/state/checkpoint.hpp"
#include "crater/state/run_result.hpp"

namespace crater {

struct ImpactRunState {
  SimulationCounters counters;  // the quiescence counts travel per rank, not in here
  ProjectileState projectile;
  double bottom_height = 0.0;  // the container bottom
  double impact_speed = 0.0;
  double map_radius = 0.0;  // the height maps' reach
  std::int64_t grain_count = 0;
  double wall_seconds = 0.0;  // the impact's wall and CPU time before the checkpoint
  double cpu_seconds = 0.0;
  // The result so far: its header, grids, initial height map, θ slices and frames.
  RunResult result;
  ProjectileProbe::State probe;
  double below_since = -1.0;  // the stop rule's
  std::size_t reported_samples = 0;
  std::vector<double> before_triggers, after_triggers;  // the observer lists' next instants
};

std::vector<char> pack_run_state(const ImpactRunState& state);
// Throws std::runtime_error when the bytes end early or run over.
ImpactRunState unpack_run_state(const std::vector<char>& bytes);

// Collective: the simulation's part of a checkpoint (everything but run_state and phase),
// complete on rank 0; an impact's and a bed preparation's alike.
ImpactCheckpoint gather_simulation_state(const Simulation& sim, const std::string& spec_json);

// Collective: the checkpoint of the simulation's current state, complete on rank 0 (the other
// ranks get an empty one). `state` is rank 0's.
ImpactCheckpoint gather_checkpoint(const Simulation& sim, const ImpactRunState& state,
                                   const std::string& spec_json);

// This rank's grains, pair records and quiescence counts: its own slice when the checkpoint
// has this rank count, else the grains `domain` gives it (with every record that touches one,
// and the counts on rank 0).
struct CheckpointPart {
  Particles grains;
  std::vector<PairContactRecord> contacts;
  std::int64_t grain_steps = 0;
  std::int64_t awake_grain_steps = 0;
};
CheckpointPart checkpoint_part(const ImpactCheckpoint& checkpoint, const Communicator& comm,
                               const DomainDecomposition& domain);

}  // namespace crater
