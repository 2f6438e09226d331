// Applies a scene's model reductions (scene_config.hpp, ModelReduction) to a copy of what the
// user asked for: the choice from the measured catalogue when an error bound is given, the
// stiffness scale, and container auto-sizing with its warnings. Called once, by resolve()
// (run_plan.hpp), so that every later stage (bed hash, time step, engine) sees the reduced model.
#pragma once

#include <string>
#include <vector>

#include "crater/state/scene_config.hpp"

namespace crater {

// What the reductions chose and found, for the results (RunPlan, ModelRecord).
struct ModelChoice {
  double stiffness_scale = 1.0;  // the grain and projectile moduli were multiplied by this
  std::string chosen_model;      // the catalogue's name, when error_bound chose
  double recommended_container_diameter = 0.0;  // the auto-sizing advice (m)
  double recommended_bed_depth = 0.0;
  std::vector<std::string> warnings;  // what the reductions found (a container too small, ...)
};

// Turns `scene` into the scene as run: moduli scaled, the catalogue's knobs set, the container
// sized. The applied knobs are left neutral (stiffness_scale 1, error_bound 0), so the result
// reads as a scene without reductions and validate_scene checks it as it will run.
ModelChoice apply_model_reduction(SceneConfig& scene);

}  // namespace crater
