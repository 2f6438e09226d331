// Closed-form scales of one undamped head-on Hertz collision at approach speed v, used to place
// the stability map's points and the tests' thresholds in physical units rather than in steps.
//   peak overlap (energy balance ½ m_c v² = (8/15) E_c √r_c δ^{5/2}, hertz_elastic_energy):
//     δ_max = (15 m_c v² / (16 E_c √r_c))^{2/5}
//   tangent stiffness of F = (4/3) E_c √r_c δ^{3/2} at δ_max:  k_max = dF/dδ = 2 E_c √(r_c δ_max)
//   velocity Verlet on x'' = −ω² x is stable for ω dt < 2 (the one-step map's trace is
//   2 − ω² dt², of modulus below 2), so the stiffest moment of the collision is stable for
//     dt < dt_c = 2 / ω_max,  ω_max = √(k_max / m_c).
// With the Hertz duration T_H = 2.87 (m_c² / (r_c E_c² v))^{1/5} (time_step.hpp), ω_max T_H is a
// pure number (≈ 4.03), so dt_c ≈ T_H / 2: a collision needs about two steps to stay bounded.
#pragma once

#include <cmath>

#include "crater/contact/contact_parameters.hpp"

namespace crater {

// The reduced quantities of one kind of contact (PHYSICS.md: m_c, r_c, E_c).
struct HertzContact {
  double m_c = 0.0;
  double r_c = 0.0;
  double e_c = 0.0;
};

inline double sphere_mass(double radius, double density) {
  return density * (4.0 / 3.0) * M_PI * radius * radius * radius;
}

// Two spheres (radii r_i, r_j, masses m_i, m_j); m_j = r_j = ∞ (a wall) is not needed here.
inline HertzContact hertz_contact(double r_i, double m_i, double r_j, double m_j,
                                  const ContactParameters& p) {
  return {m_i * m_j / (m_i + m_j), r_i * r_j / (r_i + r_j), p.effective_youngs};
}

inline double hertz_peak_overlap(const HertzContact& c, double speed) {
  return std::pow(15.0 * c.m_c * speed * speed / (16.0 * c.e_c * std::sqrt(c.r_c)), 0.4);
}

inline double hertz_peak_stiffness(const HertzContact& c, double speed) {
  return 2.0 * c.e_c * std::sqrt(c.r_c * hertz_peak_overlap(c, speed));
}

inline double verlet_critical_time_step(const HertzContact& c, double speed) {
  return 2.0 / std::sqrt(hertz_peak_stiffness(c, speed) / c.m_c);
}

}  // namespace crater
