// The impact: the projectile starts touching the surface centre, moving down at V_p = √(2gh)
// (or the given V_p) with its initial spin, and the run lasts until the projectile is at rest
// and the bed has calmed, or stop.max_time. Observers record kinematics, θ slices and the
// surface height maps; the result holds everything io/ writes.
#pragma once

#include <cstddef>
#include <functional>

#include "crater/parallel/communicator.hpp"
#include "crater/run_plan.hpp"
#include "crater/state/checkpoint.hpp"
#include "crater/state/prepared_bed.hpp"
#include "crater/state/progress.hpp"
#include "crater/state/run_result.hpp"

namespace crater {

// Observers of a running impact, called on every rank (the callers decide who reports).
struct ImpactListener {
  ProgressCallback progress;
  // New projectile samples: series entries [first, size).
  std::function<void(const KinematicsSeries& series, std::size_t first)> kinematics;
  // A new θ slice: frame `frame` of the slices.
  std::function<void(const TemperatureSlices& slices, std::size_t frame)> temperature;
};

// `bed` is this rank's part (see parallel/bed_distribution.hpp); the result is complete on
// rank 0 (snapshots are gathered there), the other ranks hold the same observables. `plan` is
// resolve()'s (or plan_for() of a scene built as run). With `checkpoints` enabled the run
// sends its checkpoints there and, on a stop signal, stops after one (RunStopped).
RunResult run_impact(const RunPlan& plan, const PreparedBed& bed, const ImpactListener& listener,
                     const Communicator& comm = serial_communicator(),
                     const CheckpointSink& checkpoints = {});

// Continues the impact of a checkpoint (every rank is given the whole of it) with the plan of
// its spec. On the rank count it was taken on the result is bit-identical to the uninterrupted
// run's; on another the grains are shared out anew and the run differs by round-off, which a
// granular impact amplifies (chaos) within its bed-to-bed spread.
RunResult resume_impact(const RunPlan& plan, const ImpactCheckpoint& checkpoint,
                        const ImpactListener& listener,
                        const Communicator& comm = serial_communicator(),
                        const CheckpointSink& checkpoints = {});

}  // namespace crater
