// The full contact law of one pair: normal Hertz + tangential Mindlin/Coulomb + rolling
// resistance, for sphere–sphere and sphere–wall alike (a wall is body j with zero velocity,
// zero lever arm, infinite mass and radius, so r_c = r_i and m_c = m_i).
// This is the arithmetic only, composed from the forms the registry names
// (sub_model_registry.hpp); the loops that find pairs and keep histories live elsewhere.
#pragma once

#include "crater/contact/contact_geometry.hpp"
#include "crater/contact/contact_history.hpp"
#include "crater/contact/hertz_normal.hpp"
#include "crater/contact/mindlin_tangential.hpp"
#include "crater/contact/rolling_resistance.hpp"
#include "crater/contact/sub_model_registry.hpp"
#include "crater/core/vec3.hpp"

namespace crater {

struct BodyMotion {
  Vec3 velocity;
  Vec3 angular_velocity;
};

struct ContactOutcome {
  Vec3 force_on_i;  // body j receives −force_on_i
  Vec3 torque_on_i;
  Vec3 torque_on_j;
  double normal_force;
};

// Lever arms of the tangential force. LIGGGHTS (surface_model_default.h) puts the contact point
// in the middle of the overlap, r − δ_n/2 from each centre (from the sphere's only, for a wall);
// LAMMPS' form uses the radii.
template <typename Tangential>
inline void contact_levers(const ContactGeometry& g, double& lever_i, double& lever_j) {
  lever_i = g.lever_i;
  lever_j = g.lever_j;
  if constexpr (Tangential::kMidOverlapLevers) {
    lever_i -= 0.5 * g.overlap;
    if (lever_j > 0.0) lever_j -= 0.5 * g.overlap;
  }
}

// What body j is: a sphere (a grain or the projectile) or a wall (at rest, lever 0).
enum class Partner { kSphere, kWall };

// The relative spin a rolling form sees: ω_i − ω_j. LIGGGHTS' rolling forms read a wall
// contact's spin as its surface model scaled it for the tangential velocity, ω_i (r − δ_n/2) /
// (r − δ_n) (surface_model_default.h's wr, which the wall branch of rolling_model_epsd*.h reads
// where a pair's reads ω_i − ω_j): 1 + δ_n/2r to first order, 2e-3 for a grain resting on the
// bottom. The forms marked kWallSpinAsLiggghts do the same, in LIGGGHTS' order of operations, so
// that a grain on a wall rolls as in LIGGGHTS to the last bit (docs/model.md, "Where the states
// part").
template <typename Rolling, Partner kPartner>
inline Vec3 rolling_relative_spin(const ContactGeometry& g, const BodyMotion& i,
                                  const BodyMotion& j) {
  if constexpr (kPartner == Partner::kWall && Rolling::kWallSpinAsLiggghts) {
    const double contact_radius = g.lever_i - 0.5 * g.overlap;
    const double inverse_distance = 1.0 / (g.lever_i - g.overlap);
    return (contact_radius * i.angular_velocity) * inverse_distance;
  } else {
    return i.angular_velocity - j.angular_velocity;
  }
}

// The rolling torque on body i (body j receives its opposite); `history` is updated. Without
// rolling friction there is none, whatever the form.
template <typename Rolling>
inline Vec3 rolling_resistance_torque(Vec3& history, const Vec3& normal, const Vec3& relative_spin,
                                      const RollingContact& c, const ContactParameters& p,
                                      double dt) {
  if (p.rolling_friction == 0.0) return Vec3::Zero();
  return Rolling::torque(history, normal, relative_spin, c, p, dt);
}

// One contact with the forms `Forms` (a ContactForms<T, R>: the loops pick it once per call with
// with_contact_forms, sub_model_registry.hpp). Inlined into the pair loops: it is the innermost,
// hottest code of the engine.
template <typename Forms, Partner kPartner = Partner::kSphere>
[[gnu::always_inline]] inline ContactOutcome evaluate_contact(const ContactGeometry& g,
                                                              const BodyMotion& i,
                                                              const BodyMotion& j,
                                                              const ContactParameters& p,
                                                              ContactHistory& history, double dt) {
  using Tangential = typename Forms::Tangential;
  using Rolling = typename Forms::Rolling;
  const Vec3& n = g.normal;
  double lever_i, lever_j;
  contact_levers<Tangential>(g, lever_i, lever_j);
  // Velocity of i's surface relative to j's at the contact point.
  const Vec3 relative_velocity =
      i.velocity - j.velocity -
      (lever_i * i.angular_velocity + lever_j * j.angular_velocity).cross(n);
  const double normal_speed = relative_velocity.dot(n);  // > 0 when separating
  const NormalForce fn = hertz_normal_force(g.overlap, -normal_speed, g.size, p);

  const Vec3 tangential_velocity = relative_velocity - normal_speed * n;
  const Vec3 ft = Tangential::force(history.shear, n, tangential_velocity, fn, p, dt);
  const RollingContact rc{fn.stiffness, fn.contact_length, g.r_c, fn.magnitude, g.rolling_inertia};
  const Vec3 rolling = rolling_resistance_torque<Rolling>(
      history.rolling, n, rolling_relative_spin<Rolling, kPartner>(g, i, j), rc, p, dt);

  // The tangential force acts at −lever_i n from i and, reversed, at +lever_j n from j:
  // both torques are −lever n × F_t.
  const Vec3 n_cross_ft = n.cross(ft);
  ContactOutcome out;
  out.force_on_i = fn.magnitude * n + ft;
  out.torque_on_i = -lever_i * n_cross_ft + rolling;
  out.torque_on_j = -lever_j * n_cross_ft - rolling;
  out.normal_force = fn.magnitude;
  return out;
}

}  // namespace crater
