// resolve(): the one step from what a scene asks for (SceneConfig, as the spec adapter read it)
// to what a run is made of: the impact speed, the time step with its warnings, the simulation
// settings (quiescence included), the stop rule and the record of the model used. Bed
// preparation and the impact take their settings from here, so a setting that follows from
// the scene is worked out in one place.
#pragma once

#include <string>
#include <vector>

#include "crater/observers/stop_criterion.hpp"
#include "crater/run_result.hpp"
#include "crater/scene_config.hpp"
#include "crater/simulation.hpp"
#include "crater/time_step.hpp"

namespace crater {

struct RunPlan {
  SceneConfig scene;          // the scene as run
  double impact_speed = 0.0;  // V_p
  TimeStepChoice time_step;   // at V_p (throws UnstableTimeStep when refused)
  SimulationSettings impact;  // the impact's settings, quiescence included
  StopRule stop;
  ModelRecord model;                  // what results record of the model (awake fraction later)
  std::vector<std::string> warnings;  // the time step's, then the model reductions'
};

RunPlan resolve(const SceneConfig& scene);

// Settings shared by every phase (time step, skin, gravity, overlap limit); no quiescence.
SimulationSettings simulation_settings(const SceneConfig& scene, double time_step);

}  // namespace crater
