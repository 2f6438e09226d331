// Rolling resistance: an elastic–plastic spring on the accumulated relative rolling rotation
// Δθ_r (paper's Appendix, T_r = −k_r Δθ_r, k_r = μ_r r_c F_n / θ_r^m), capped at μ_r r_c F_n.
// The stiffness follows LIGGGHTS' EPSD2 model, k_r = 2.25 μ_r² r_c² κ_n, which is the paper's form
// with the mobilisation angle θ_r^m = δ_n / (2.25 μ_r r_c). Damping is omitted (Derakhshani et al.).
#pragma once

#include <algorithm>
#include <cmath>

#include "crater/contact/contact_parameters.hpp"
#include "crater/contact/mindlin_tangential.hpp"
#include "crater/vec3.hpp"

namespace crater {

// Returns the rolling torque on body i (body j receives its opposite); `rolling` is updated.
inline Vec3 rolling_resistance_torque(Vec3& rolling, const Vec3& normal,
                                      const Vec3& relative_angular_velocity, double normal_stiffness,
                                      double r_c, double normal_force, const ContactParameters& p,
                                      double dt) {
  if (p.rolling_friction == 0.0) return Vec3::Zero();
  rotate_into_tangent_plane(rolling, normal);
  rolling += (relative_angular_velocity - normal * normal.dot(relative_angular_velocity)) * dt;
  const double mu_r_rc = p.rolling_friction * r_c;
  const double stiffness = 2.25 * mu_r_rc * mu_r_rc * normal_stiffness;
  Vec3 torque = -stiffness * rolling;
  const double limit = mu_r_rc * std::max(normal_force, 0.0);
  const double torque_sq = torque.squaredNorm();
  if (torque_sq > limit * limit) {
    torque *= limit / std::sqrt(torque_sq);
    rolling = -torque / stiffness;  // plastic: the spring keeps only the capped part
  }
  return torque;
}

}  // namespace crater
