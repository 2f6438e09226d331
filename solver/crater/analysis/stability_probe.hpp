// Classifies one time step for one material and impact speed as the stability map does, by
// running the three probes through the production engine:
//   (a) a head-on grain–grain collision and (b) a grain striking the projectile, each at the
//       scene's restitution ε, at five contact phases (the worst is kept);
//   (c) an elastic, frictionless agitated pack for the integrator's energy drift.
// Classes, in the order they are decided:
//   too soft    the analytic Hertz peak overlap at this speed is beyond the engine's overlap
//               limit, or the probes pass that limit at a converged step (100 per Hertz time;
//               in the pack several grains load one): the engine stops such contacts at any
//               time step, so this is a property of the material and speed, not of the step;
//   unstable    the engine's blow-up detection stopped a probe, a collision never ended, a
//               dissipative collision created energy (ε_measured > 1), or the pack's energy grew
//               by more than the engine's own growth tolerance;
//   inaccurate  |ε_measured − ε| / ε > kRestitutionErrorBound, or the pack's energy drift is
//               beyond kEnergyDriftBound;
//   stable      otherwise.
#pragma once

#include <optional>
#include <string>

#include "crater/analysis/collision_probe.hpp"
#include "crater/analysis/pack_probe.hpp"
#include "crater/state/scene_config.hpp"

namespace crater {

// 1 %: ten times the converged law's own error (PHYSICS.md: ε to 0.1 % with a fine step), so a
// step beyond it changes the rebound more than the contact law's accuracy allows — and by more
// than the spread of measured restitution coefficients that ε = 0.6 stands for.
inline constexpr double kRestitutionErrorBound = 0.01;
// 1e-3 of the pack's energy over its run (about ten collisions per grain): 1e-4 per collision,
// below 1/1000 of the 64 % (1 − ε²) that a real ε = 0.6 collision dissipates, so a numerical
// energy error of this size is invisible beside the physical losses.
inline constexpr double kEnergyDriftBound = 1e-3;
// Hertz durations the pack runs for.
inline constexpr double kPackHertzTimes = 40.0;

enum class StabilityClass { kStable, kInaccurate, kUnstable, kTooSoft };
// What choose_time_step says of the same step for a scene of this material and speed.
enum class StepVerdict { kAccept, kWarn, kRefuse };

const char* to_string(StabilityClass c);
const char* to_string(StepVerdict v);

struct StabilityPoint {
  Material grain{1e8, 0.3, 2600.0};
  double diameter = 6e-4;  // the smallest grain: it sets T_R and the shortest collisions
  double restitution = 0.6;
  double speed = 1.0;      // impact speed V_p = relative speed of the probes' collisions (m/s)
  double time_step = 0.0;  // s
  bool run_pack = true;    // the pack probe is the slowest; tests of collisions may skip it
};

struct StabilityReport {
  // Time scales: T_R of the grain (time_step.hpp); the shorter Hertz time of grain–grain and
  // grain–projectile at the speed; 2 / ω_max and the analytic δ_max / r of the stiffer and the
  // deeper of the two contacts (hertz_estimates.hpp).
  double rayleigh_time = 0.0;
  double hertz_time = 0.0;
  double critical_time_step = 0.0;
  double predicted_overlap_ratio = 0.0;
  // The probes (collisions: the worst of the phases).
  CollisionMeasurement grains;
  CollisionMeasurement projectile;
  PackMeasurement pack;
  double restitution_error = 0.0;   // larger of the two collisions'
  double peak_overlap_ratio = 0.0;  // largest over all probes
  StabilityClass cls = StabilityClass::kStable;
  std::string reason;  // what decided the class (empty when stable)
  StepVerdict verdict = StepVerdict::kAccept;
  std::string verdict_message;  // choose_time_step's refusal or warnings
};

// The scene the probes run: the point's grain (one size class), the default projectile, walls
// and coefficients (ε for every contact), numerics.time_step = dt, impact speed v.
SceneConfig probe_scene(const StabilityPoint& point);

// Steps per Hertz time of the converged reference run of too_soft_for_speed.
inline constexpr double kReferenceStepsPerCollision = 100.0;

// Whether the grains are too soft for the point's speed (the point's time step is not used).
bool too_soft_for_speed(const StabilityPoint& point);

// `too_soft`: too_soft_for_speed(point) when the caller has it (a sweep computes it once per
// stiffness and speed); computed here otherwise.
StabilityReport probe_stability(const StabilityPoint& point,
                                std::optional<bool> too_soft = std::nullopt);

}  // namespace crater
