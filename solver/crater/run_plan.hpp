// resolve(): the one step from what the user asked for (SceneConfig, as the spec adapter read
// and validated it) to what a run is made of: the scene as run (model reductions applied and the
// result admitted), the impact speed, the time step with its warnings, the simulation settings
// (quiescence included), the stop rule and the record of the model used. Bed preparation, the
// impact, the benchmark and the server's admission and cost estimate take their settings from
// here, so a setting that follows from the scene is worked out in one place.
#pragma once

#include <string>
#include <vector>

#include "crater/admission/time_step.hpp"
#include "crater/model/model_reduction.hpp"
#include "crater/observers/stop_criterion.hpp"
#include "crater/simulation/simulation.hpp"
#include "crater/state/run_result.hpp"
#include "crater/state/scene_config.hpp"

namespace crater {

struct RunPlan {
  SceneConfig scene;          // the scene as run: the user's with the model reductions applied
  double impact_speed = 0.0;  // V_p
  TimeStepChoice time_step;   // at V_p
  SimulationSettings impact;  // the impact's settings, quiescence included
  StopRule stop;
  ModelRecord model;                  // what results record of the model (awake fraction later)
  std::vector<std::string> warnings;  // the time step's, then the model reductions'
};

// Applies the model reductions to a copy of `asked` and admits the result: validate_scene (the
// reductions can leave it inadmissible: auto-sizing scales the counts and the container, a
// catalogue choice the time step), the impact's time step and overlap at V_p
// (impact_admission.hpp) and the impact point against the container (model/). Throws SpecError
// naming the field. `asked` is validated already (scene_from_json).
RunPlan resolve(const SceneConfig& asked);

// The plan of a scene already as run (no reductions left to apply, not validated again): what
// resolve() ends with, and what a scene built in code (tests, the benchmark's phases) runs with.
// Throws UnstableTimeStep for a time step choose_time_step refuses.
RunPlan plan_for(const SceneConfig& scene, ModelChoice choice = {});

// Settings shared by every phase (time step, skin, gravity, overlap limit); no quiescence.
SimulationSettings simulation_settings(const SceneConfig& scene, double time_step);

}  // namespace crater
