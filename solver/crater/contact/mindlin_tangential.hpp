// Mindlin tangential spring–dashpot with a Coulomb limit (paper's Appendix):
//   F_t = −κ_t δ_t − γ_t v_t,  κ_t = 8 G_c √(r_c δ_n),  γ_t = −2√(5/6) β √(κ_t m_c).
// δ_t is the contact's history, kept in the current tangent plane so that a rolling pair does
// not build spurious normal shear. Two forms of the limit (sub_model_registry.hpp):
// - capped spring + dashpot (LAMMPS' granular form): |F_t| ≤ μ max(F_n, 0), the whole force
//   scaled, δ_t truncated so that the spring alone carries the capped force;
// - LIGGGHTS' tangential_model_history.h: the spring alone is tested against μ|F_n|.
#pragma once

#include <algorithm>
#include <cmath>

#include "crater/contact/contact_parameters.hpp"
#include "crater/core/vec3.hpp"

namespace crater {

// Projects a history vector onto the plane normal to n without changing its length.
inline void rotate_into_tangent_plane(Vec3& history, const Vec3& normal) {
  const double length_sq = history.squaredNorm();
  if (length_sq == 0.0) return;
  history -= normal * normal.dot(history);
  const double projected_sq = history.squaredNorm();
  if (projected_sq > 0.0) history *= std::sqrt(length_sq / projected_sq);
}

// Capped spring + dashpot. Returns the tangential force on body i; `shear` is updated in place.
// contact_length is a = √(r_c δ_n) and damping_root √(a m_c), both from the normal law.
inline Vec3 mindlin_tangential_force(Vec3& shear, const Vec3& normal,
                                     const Vec3& tangential_velocity, double contact_length,
                                     double damping_root, double normal_force,
                                     const ContactParameters& p, double dt) {
  rotate_into_tangent_plane(shear, normal);
  shear += tangential_velocity * dt;
  const double stiffness = 8.0 * p.effective_shear * contact_length;  // κ_t
  const double damping = p.tangential_damping_scale * damping_root;  // γ_t = −2√(5/6)β√(κ_t m_c)
  Vec3 force = -stiffness * shear - damping * tangential_velocity;
  const double limit = p.friction * std::max(normal_force, 0.0);
  const double force_sq = force.squaredNorm();
  if (force_sq > limit * limit) {
    force *= force_sq > 0.0 ? limit / std::sqrt(force_sq) : 0.0;
    shear = -(force + damping * tangential_velocity) / stiffness;  // truncated history
  }
  return force;
}

// LIGGGHTS' form. δ_t += v_t dt, then its normal part is removed (a projection, no rescaling).
// Sliding when κ_t|δ_t| > μ|F_n|: F_t is the spring force scaled to μ|F_n|, δ_t = −F_t/κ_t, and
// no dashpot acts; sticking: F_t = −κ_t δ_t − γ_t v_t, which may exceed μ|F_n| by the dashpot.
inline Vec3 liggghts_tangential_force(Vec3& shear, const Vec3& normal,
                                      const Vec3& tangential_velocity, double contact_length,
                                      double damping_root, double normal_force,
                                      const ContactParameters& p, double dt) {
  shear += tangential_velocity * dt;
  shear -= normal * normal.dot(shear);
  const double stiffness = 8.0 * p.effective_shear * contact_length;  // κ_t
  Vec3 spring = -stiffness * shear;
  const double limit = p.friction * std::abs(normal_force);
  const double spring_sq = spring.squaredNorm();
  if (spring_sq > limit * limit) {
    spring *= limit / std::sqrt(spring_sq);
    shear = -spring / stiffness;
    return spring;
  }
  return spring - p.tangential_damping_scale * damping_root * tangential_velocity;
}

}  // namespace crater
