// Velocity Verlet (symplectic, second order) for translation and rotation of spheres, split as
// LAMMPS does: a half kick and a drift before the forces, a half kick after. With velocity-
// dependent forces (damping) the second half kick uses forces evaluated at v(t + dt/2).
// Only owned grains are integrated; ghosts are refreshed from their owners.
#pragma once

#include "crater/core/vec3.hpp"
#include "crater/state/particles.hpp"
#include "crater/state/projectile.hpp"

namespace crater {

inline void kick_and_drift(Particles& g, double dt) {
  const double half = 0.5 * dt;
  for (std::size_t i = 0; i < g.owned(); ++i) {
    g.velocity[i] += half * (g.force[i] * g.inverse_mass[i]);
    g.angular_velocity[i] += half * (g.torque[i] * g.inverse_inertia[i]);
    g.position[i] += dt * g.velocity[i];
  }
}

inline void kick(Particles& g, double dt) {
  const double half = 0.5 * dt;
  for (std::size_t i = 0; i < g.owned(); ++i) {
    g.velocity[i] += half * (g.force[i] * g.inverse_mass[i]);
    g.angular_velocity[i] += half * (g.torque[i] * g.inverse_inertia[i]);
  }
}

inline Vec3 projectile_force(const ProjectileState& p, const Vec3& gravity) {
  return p.contact_force + p.mass * gravity;
}

inline void kick_and_drift(ProjectileState& p, const Vec3& gravity, double dt) {
  if (!p.active) return;
  p.velocity += (0.5 * dt / p.mass) * projectile_force(p, gravity);
  p.angular_velocity += (0.5 * dt / p.inertia) * p.contact_torque;
  p.position += dt * p.velocity;
}

inline void kick(ProjectileState& p, const Vec3& gravity, double dt) {
  if (!p.active) return;
  p.velocity += (0.5 * dt / p.mass) * projectile_force(p, gravity);
  p.angular_velocity += (0.5 * dt / p.inertia) * p.contact_torque;
}

}  // namespace crater
