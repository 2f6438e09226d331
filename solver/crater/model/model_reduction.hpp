// Applies a scene's model reductions (scene_config.hpp, ModelReduction) to its SceneConfig:
// the choice from the measured catalogue when an error bound is given, the stiffness scale,
// and container auto-sizing with its warnings. Called once by the spec adapter, after
// validation, so that every later stage (bed hash, time step, engine) sees the reduced model.
#pragma once

#include "crater/scene_config.hpp"

namespace crater {

void apply_model_reduction(SceneConfig& scene);

}  // namespace crater
