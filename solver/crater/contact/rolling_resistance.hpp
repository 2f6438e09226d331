// Rolling resistance: an elastic–plastic spring on the relative rolling of a contact (paper's
// Appendix: T_r = −k_r Δθ_r, k_r = μ_r r_c F_n / θ_r^m, capped at μ_r r_c F_n), in the forms of
// sub_model_registry.hpp, which composes each form from the stiffness and torque below.
// ω_rel,t is the relative angular velocity ω_i − ω_j without its normal (torsion) part; the
// history vector is the accumulated angle Δθ_r for the angle spring, and the accumulated spring
// torque for the LIGGGHTS EPSD forms (rolling_model_epsd*.h).
#pragma once

#include <algorithm>
#include <cmath>

#include "crater/contact/contact_parameters.hpp"
#include "crater/contact/mindlin_tangential.hpp"
#include "crater/core/vec3.hpp"

namespace crater {

// What the rolling law needs of the normal law and the geometry.
struct RollingContact {
  double normal_stiffness;  // κ_n = (4/3) E_c a
  double contact_length;    // a = √(r_c δ_n)
  double r_c;               // effective radius
  double normal_force;      // F_n, damping included
  double rolling_inertia;   // I_r for the EPSD dashpot (0 when it is off)
};

// k_r of each form (LIGGGHTS: epsd and epsd3 use cdata.kn = κ_n, epsd2 cdata.kt = κ_t).
// epsd and the angle spring: k_r = 2.25 μ_r² r_c² κ_n.
inline double epsd_rolling_stiffness(const RollingContact& c, const ContactParameters& p) {
  const double mu_r_rc = p.rolling_friction * c.r_c;
  return 2.25 * mu_r_rc * mu_r_rc * c.normal_stiffness;
}

// epsd2: k_r = κ_t r_c², κ_t = 8 G_c a.
inline double epsd2_rolling_stiffness(const RollingContact& c, const ContactParameters& p) {
  return 8.0 * p.effective_shear * c.contact_length * c.r_c * c.r_c;
}

// epsd3: k_r = k_s μ_r² r_c² κ_n.
inline double epsd3_rolling_stiffness(const RollingContact& c, const ContactParameters& p) {
  const double mu_r_rc = p.rolling_friction * c.r_c;
  return p.forms.rolling_stiffness_factor * mu_r_rc * mu_r_rc * c.normal_stiffness;
}

// Angle spring (crater ≤ 0.5): T = −k_r Δθ_r with the current k_r, |T| ≤ μ_r r_c max(F_n, 0);
// Δθ_r is kept in the tangent plane and truncated on full mobilisation. Returns the torque on i.
inline Vec3 angle_spring_rolling_torque(Vec3& angle, const Vec3& normal, const Vec3& relative_spin,
                                        const RollingContact& c, const ContactParameters& p,
                                        double stiffness, double dt) {
  rotate_into_tangent_plane(angle, normal);
  angle += (relative_spin - normal * normal.dot(relative_spin)) * dt;
  Vec3 torque = -stiffness * angle;
  const double limit = p.rolling_friction * c.r_c * std::max(c.normal_force, 0.0);
  const double torque_sq = torque.squaredNorm();
  if (torque_sq > limit * limit) {
    torque *= limit / std::sqrt(torque_sq);
    angle = -torque / stiffness;  // plastic: the spring keeps only the capped part
  }
  return torque;
}

// LIGGGHTS' EPSD forms: the spring torque M grows by k_r ω_rel,t dt each step and is capped at
// μ_r r_c |F_n|; below the cap a dashpot 2 η_r √(I_r k_r) ω_rel,t is added when the form has one
// (epsd, epsd3; off when η_r = 0; epsd2 has none). The torque on i is −M (minus the dashpot).
inline Vec3 epsd_rolling_torque(Vec3& spring_torque, const Vec3& normal, const Vec3& relative_spin,
                                const RollingContact& c, const ContactParameters& p,
                                double stiffness, bool has_dashpot, double dt) {
  const Vec3 rolling_spin = relative_spin - normal * normal.dot(relative_spin);
  spring_torque += stiffness * dt * rolling_spin;
  const double limit = p.rolling_friction * c.r_c * std::abs(c.normal_force);
  const double torque_sq = spring_torque.squaredNorm();
  if (torque_sq > limit * limit) {
    spring_torque *= limit / std::sqrt(torque_sq);
    return -spring_torque;  // fully mobilised: no dashpot
  }
  const bool dashpot = has_dashpot && p.forms.rolling_viscous_damping > 0.0;
  if (!dashpot) return -spring_torque;
  const double coefficient =
      2.0 * p.forms.rolling_viscous_damping * std::sqrt(c.rolling_inertia * stiffness);
  return -spring_torque - coefficient * rolling_spin;
}

// I_r of LIGGGHTS' EPSD dashpot: 1.4 (m_i r_i²)(m_j r_j²)/(m_i r_i² + m_j r_j²); a wall (m_j r_j²
// infinite) gives 1.4 m_i r_i².
inline double rolling_inertia(double m_i, double r_i, double m_j, double r_j) {
  const double a = m_i * r_i * r_i, b = m_j * r_j * r_j;
  return 1.4 * a * b / (a + b);
}

}  // namespace crater
