#include "crater/diagnostics/energy.hpp"

#include <cstdint>

#include "crater/contact/contact_geometry.hpp"

namespace crater {

namespace {

// This rank's owned grains.
double local_kinetic_energy(const Particles& g) {
  double e = 0.0;
  for (std::size_t i = 0; i < g.owned(); ++i) {
    e += 0.5 * g.mass[i] * g.velocity[i].squaredNorm() +
         0.5 * g.angular_velocity[i].squaredNorm() / g.inverse_inertia[i];
  }
  return e;
}

// Hertz energy of the normal springs this rank evaluates: owned pairs fully, pairs with a
// ghost by half (the ghost's owner holds the other half), walls and projectile.
double local_elastic_energy(const MechanicalSystem& system) {
  const Particles& g = system.grains;
  const ContactModel& model = system.model;
  const ProjectileState& p = system.projectile;
  double elastic = 0.0;
  const NeighborList& nl = system.neighbors;
  const std::size_t n = g.owned();
  for (std::size_t i = 0; i < n && nl.offset.size() == n + 1; ++i) {
    for (std::size_t k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      const std::uint32_t j = nl.partner[k];
      const SpherePair s = sphere_pair(g.position[i], g.radius[i], g.position[j], g.radius[j]);
      if (!s.touching()) continue;
      const double share = j < n ? 1.0 : 0.5;
      elastic +=
          share * hertz_elastic_energy(s.overlap(), effective_radius(g.radius[i], g.radius[j]),
                                       model.grain_grain);
    }
  }
  const ContainerWalls& walls = system.walls;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& x = g.position[i];
    const double r = g.radius[i], m = g.mass[i];
    for (const auto& wall :
         {walls.bottom_contact(x, r, m), walls.side_contact(x, r, m), walls.lid_contact(x, r, m)}) {
      if (wall) elastic += hertz_elastic_energy(wall->overlap, wall->r_c, model.grain_wall);
    }
    if (!p.active) continue;
    const SpherePair s = sphere_pair(x, r, p.position, p.radius);
    if (!s.touching()) continue;
    elastic +=
        hertz_elastic_energy(s.overlap(), effective_radius(r, p.radius), model.grain_projectile);
  }
  return elastic;
}

}  // namespace

EnergyBreakdown mechanical_energy(const MechanicalSystem& system) {
  const Particles& g = system.grains;
  const double bottom = system.walls.bottom;
  const double gravity = system.gravity;
  double parts[3] = {local_kinetic_energy(g), 0.0,
                     local_elastic_energy(system)};  // kinetic, potential, elastic
  for (std::size_t i = 0; i < g.owned(); ++i) {
    parts[1] += g.mass[i] * gravity * (g.position[i].y() - bottom);
  }
  system.comm.sum(parts, 3);
  EnergyBreakdown e{parts[0], parts[1], parts[2]};
  const ProjectileState& p = system.projectile;
  if (p.active) {  // the same on every rank: counted once
    e.kinetic += 0.5 * p.mass * p.velocity.squaredNorm() +
                 0.5 * p.inertia * p.angular_velocity.squaredNorm();
    e.potential += p.mass * gravity * (p.position.y() - bottom);
  }
  return e;
}

double grain_kinetic_energy(const Particles& grains, const Communicator& comm) {
  return comm.sum(local_kinetic_energy(grains));
}

}  // namespace crater
