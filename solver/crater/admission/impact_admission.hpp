// Admission of the impact itself: the two checks that otherwise fail a run only at the first
// steps of the impact, after a bed was prepared for it, run on the spec at submission.
//   1. choose_time_step (time_step.hpp) at the impact speed V_p: a collision at V_p must last
//      at least kMinStepsPerCollision steps.
//   2. The Hertz peak overlap (contact/hertz_estimates.hpp) of a grain struck at V_p, by the
//      projectile and by another grain, must stay below numerics.max_overlap_fraction of the
//      smallest grain's radius, the limit the engine's blow-up check fails a run at.
// A refused scene names the field to change (the speed field, or the grain modulus when the
// speed is one the default sand would take) and the largest speed or smallest modulus the
// scene supports, found by bisection on the same two checks.
#pragma once

#include "crater/state/scene_config.hpp"

namespace crater {

// What the two checks say of a scene at a speed.
struct ImpactFeasibility {
  bool time_step_ok = true;
  bool overlap_ok = true;
  double overlap_ratio = 0.0;     // predicted peak overlap / smallest grain radius
  std::string time_step_problem;  // choose_time_step's refusal, when it refuses
  bool ok() const { return time_step_ok && overlap_ok; }
};

ImpactFeasibility impact_feasibility(const SceneConfig& scene, double speed);

// Throws SpecError when impact_feasibility refuses the scene at its impact speed. `scene` has
// its model reduction applied (moduli already scaled by stiffness_scale, which the message
// divides out again to speak of the spec's own youngs_modulus).
void validate_impact(const SceneConfig& scene, double stiffness_scale);

}  // namespace crater
