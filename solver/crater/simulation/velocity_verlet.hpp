// Velocity Verlet (symplectic, second order) for translation and rotation of spheres, split as
// LAMMPS does: a half kick and a drift before the forces, a half kick after. With velocity-
// dependent forces (damping) the second half kick uses forces evaluated at v(t + dt/2).
// Only owned grains are integrated; ghosts are refreshed from their owners.
#pragma once

#include "crater/core/vec3.hpp"
#include "crater/neighbor/motion_gauge.hpp"
#include "crater/state/particles.hpp"
#include "crater/state/projectile.hpp"

namespace crater {

// A grain's force and torque at the start of a force evaluation: its weight alone.
inline void restart_force(Particles& g, std::size_t i, const Vec3& gravity) {
  g.force[i] = g.mass[i] * gravity;
  g.torque[i].setZero();
}

// The first half kick and the drift, fused with the two sweeps that would otherwise each stream the
// grains' arrays again before the step's forces (issue 29; docs/performance.md, "Where the misses
// fall"): the displacement since the last list build, seen by `moved`, and the forces restarted
// once they have been used. The same arithmetic as the three sweeps, so the same bits.
inline void kick_drift_and_restart_forces(Particles& g, double dt, const Vec3& gravity,
                                          MotionGauge& moved) {
  const double half = 0.5 * dt;
  for (std::size_t i = 0; i < g.owned(); ++i) {
    g.velocity[i] += half * (g.force[i] * g.inverse_mass[i]);
    g.angular_velocity[i] += half * (g.torque[i] * g.inverse_inertia[i]);
    g.position[i] += dt * g.velocity[i];
    moved.see(i, g.position[i]);
    restart_force(g, i, gravity);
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
