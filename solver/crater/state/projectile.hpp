// The projectile: one global rigid sphere with spin, not a grain. Every domain computes its own
// grains' contacts with it; the summed force and torque advance the same state everywhere.
#pragma once

#include <cmath>

#include "crater/core/vec3.hpp"

namespace crater {

struct ProjectileState {
  bool active = false;  // false while the bed is being prepared
  double radius = 0.0;
  double mass = 0.0;
  double inertia = 0.0;  // (2/5) m R²
  Vec3 position = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();
  Vec3 angular_velocity = Vec3::Zero();
  Vec3 contact_force = Vec3::Zero();  // sum over grains, this step
  Vec3 contact_torque = Vec3::Zero();

  static ProjectileState make(double diameter, double density) {
    ProjectileState p;
    p.active = true;
    p.radius = 0.5 * diameter;
    p.mass = density * (4.0 / 3.0) * M_PI * p.radius * p.radius * p.radius;
    p.inertia = 0.4 * p.mass * p.radius * p.radius;
    return p;
  }
};

}  // namespace crater
