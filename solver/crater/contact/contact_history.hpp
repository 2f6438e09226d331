// Per-contact memory of the tangential and rolling springs (PHYSICS.md: δ_t and Δθ_r).
// It must live as long as the contact, survive neighbour-list rebuilds and move with grains.
#pragma once

#include "crater/core/vec3.hpp"

namespace crater {

struct ContactHistory {
  Vec3 shear = Vec3::Zero();    // accumulated tangential displacement δ_t (m)
  Vec3 rolling = Vec3::Zero();  // accumulated relative rolling rotation Δθ_r (rad)

  bool is_active() const { return !shear.isZero(0.0) || !rolling.isZero(0.0); }
  void reset() {
    shear.setZero();
    rolling.setZero();
  }
};

}  // namespace crater
