// Step 3 of the bed preparation (bed_preparation.hpp): the trim to a flat surface, after the
// paper: "We then computed the minimum height necessary for having a horizontal surface and
// deleted all the grains above that height" (bed.trim_rule and bed.trim_depth choose how).
#pragma once

#include "crater/bed_preparation_report.hpp"
#include "crater/bed_stepper.hpp"
#include "crater/simulation/simulation.hpp"
#include "crater/state/progress.hpp"
#include "crater/state/scene_config.hpp"

namespace crater {

// Whether the trim keeps a grain at height y of radius r, the plane at `plane`.
bool kept_by_trim(TrimRule rule, double y, double r, double plane);

// Deletes the grains above the lowest column top (less bed.trim_depth × d̄) by the scene's
// rule, on every rank; fills rep.trim_height and rep.trimmed_grains. Throws when the plane lies
// below every grain. The relaxation after it is the caller's.
void trim_to_flat(Simulation& sim, const SceneConfig& scene, const ProgressCallback& progress,
                  bed_steps::Clock::time_point t0, BedPreparationReport& rep);

}  // namespace crater
