// The impact: the projectile starts touching the surface centre, moving down at V_p = √(2gh)
// (or the given V_p) with its initial spin, and the run lasts until the projectile is at rest
// and the bed has calmed, or stop.max_time. Observers record kinematics, θ slices and the
// surface height maps; the result holds everything io/ writes.
#pragma once

#include "crater/parallel/communicator.hpp"
#include "crater/prepared_bed.hpp"
#include "crater/progress.hpp"
#include "crater/run_result.hpp"
#include "crater/scene_config.hpp"

namespace crater {

double impact_speed_of(const SceneConfig& scene);

// `bed` is this rank's part (see parallel/bed_distribution.hpp); the result is complete on
// rank 0 (snapshots are gathered there), the other ranks hold the same observables.
RunResult run_impact(const SceneConfig& scene, const PreparedBed& bed,
                     const ProgressCallback& progress,
                     const Communicator& comm = serial_communicator());

}  // namespace crater
