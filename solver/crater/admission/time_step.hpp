// Choosing and checking the time step against the two time scales a DEM step must resolve:
// the Rayleigh time of the smallest grain (elastic waves) and the Hertz contact duration at the
// impact speed (the stiffest, fastest collision of the scene).
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "crater/state/scene_config.hpp"

namespace crater {

// T_R = π r √(ρ/G) / (0.1631 ν + 0.8766), G = E / (2(1+ν)) (PHYSICS.md; Derakhshani et al.).
double rayleigh_time(double radius, const Material& m);

// Duration of a Hertz collision without damping: 2.87 (m_c² / (r_c E_c² v))^{1/5}.
double hertz_contact_time(double m_c, double r_c, double e_c, double speed);

// Thrown for a time step that cannot give a meaningful result.
class UnstableTimeStep : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct TimeStepChoice {
  double time_step = 0.0;
  double rayleigh_time = 0.0;      // of the smallest grain
  double hertz_time_impact = 0.0;  // smallest grain against the projectile at V_p (0: bed)
  double hertz_time_grains = 0.0;  // two smallest grains at V_p (the bed's: at the pour speed)
  std::vector<std::string> warnings;
};

// Limits: a step is refused above kMaxRayleighFraction of T_R or 1/kMinStepsPerCollision of the
// shorter Hertz time (such steps blow up or miss collisions), and warned about above 0.2 T_R or
// fewer than kWarnStepsPerCollision steps per collision (restitution and energy errors grow).
// The collision floor is a factor 2 in dt inside the unstable edge the stability map measured
// (2.55 steps per collision, docs/stability.md); at 5 steps a rebound is 6–8 % off, which the
// warning reports, while δ and D_c of small.json stay within 1 % of dt = 0.1 T_R (docs/model.md).
// It was 8 (a factor 3.1) until the sweep showed the extra margin bought nothing.
inline constexpr double kMaxRayleighFraction = 0.5;
inline constexpr double kWarnRayleighFraction = 0.2;
inline constexpr double kMinStepsPerCollision = 5.0;
inline constexpr double kWarnStepsPerCollision = 25.0;

TimeStepChoice choose_time_step(const SceneConfig& scene, double impact_speed);

// The bed's preparation's step (bed.rayleigh_fraction of T_R when set, else the scene's), checked
// for the bed's preparation: only grain–grain collisions, at the speed a grain reaches falling
// the insertion column (no projectile is there; with
// bed.settling_stiffness_scale < 1 the projectile's collision at the softened moduli would warn
// about a collision that never happens).
TimeStepChoice choose_bed_time_step(const SceneConfig& scene, double pour_speed);

}  // namespace crater
