// One head-on collision run through the production engine (Simulation with the scene's contact
// model and the settings a run would use, gravity off), measuring what the time step does to it:
// the rebound restitution and the deepest overlap, or the engine's own blow-up report.
#pragma once

#include <string>

#include "crater/state/scene_config.hpp"

namespace crater {

// What the grain (the scene's smallest) strikes: an equal grain, or the scene's projectile
// (grain–projectile: the stiffer contact, steel on sand).
enum class CollisionTarget { kGrain, kProjectile };

struct CollisionMeasurement {
  bool separated = false;           // false: the bodies never came apart (or passed through)
  double restitution = 0.0;         // separating / approaching normal speed, when separated
  double peak_overlap_ratio = 0.0;  // largest δ_n / grain radius the engine saw
  std::string failure;              // the engine's NumericalInstability message, if it stopped
};

// The bodies approach at relative speed `speed` along x; the first contact falls `phase` (in
// [0, 1)) of a step after the start, since with few steps per collision the outcome depends on
// where in a step the contact begins. The run continues past separation to the engine's next
// health check, so that an energy gain is seen by the same test a real run applies.
CollisionMeasurement head_on_collision(const SceneConfig& scene, CollisionTarget target,
                                       double speed, double time_step, double phase);

}  // namespace crater
