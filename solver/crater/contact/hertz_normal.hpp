// Hertz normal force with viscoelastic damping (paper's Appendix):
//   F_n = κ_n δ_n + γ_n dδ_n/dt,  κ_n = (4/3) E_c √(r_c δ_n),
//   γ_n = −2√(5/6) β √(2 E_c √(r_c δ_n) m_c).
// The damping opposes the normal relative motion (it adds repulsion while the overlap grows).
#pragma once

#include <cmath>

#include "crater/contact/contact_parameters.hpp"

namespace crater {

struct NormalForce {
  double magnitude = 0.0;       // along the normal, positive repulsive (N)
  double stiffness = 0.0;       // κ_n (N/m), the secant stiffness F_elastic / δ_n
  double contact_length = 0.0;  // a = √(r_c δ_n), shared by the tangential and rolling laws
  double damping_root = 0.0;    // √(a m_c), shared with the tangential damping
};

// The two square roots of a contact's size, a = √(r_c δ_n) and √(a m_c): they depend on the
// geometry only, so the pair loop computes them for a whole row of pairs before any force (the
// square roots of different pairs then overlap in the pipeline instead of forming one chain per
// contact with the law's arithmetic).
struct ContactSize {
  double contact_length;  // a
  double damping_root;    // √(a m_c)
};

inline ContactSize contact_size(double overlap, double r_c, double m_c) {
  const double a = std::sqrt(r_c * overlap);
  return {a, std::sqrt(a * m_c)};
}

inline NormalForce hertz_normal_force(double overlap, double overlap_rate, const ContactSize& size,
                                      const ContactParameters& p) {
  NormalForce out;
  out.contact_length = size.contact_length;
  out.stiffness = (4.0 / 3.0) * p.effective_youngs * out.contact_length;
  out.damping_root = size.damping_root;
  const double damping = p.normal_damping_scale * out.damping_root;  // γ_n
  out.magnitude = out.stiffness * overlap + damping * overlap_rate;
  return out;
}

inline NormalForce hertz_normal_force(double overlap, double overlap_rate, double r_c, double m_c,
                                      const ContactParameters& p) {
  return hertz_normal_force(overlap, overlap_rate, contact_size(overlap, r_c, m_c), p);
}

// Elastic energy stored by the Hertz spring: ∫ (4/3) E_c √r_c δ^{3/2} dδ = (8/15) E_c √r_c δ^{5/2}.
inline double hertz_elastic_energy(double overlap, double r_c, const ContactParameters& p) {
  return (8.0 / 15.0) * p.effective_youngs * std::sqrt(r_c) * std::pow(overlap, 2.5);
}

}  // namespace crater
