// The mechanical energy of a simulated system, for the numerical health check (it cannot grow:
// contacts only dissipate and the walls do no work) and for the bed's settling criterion.
#pragma once

#include "crater/forces/contact_model.hpp"
#include "crater/neighbor/neighbor_list.hpp"
#include "crater/parallel/communicator.hpp"
#include "crater/state/container_walls.hpp"
#include "crater/state/particles.hpp"
#include "crater/state/projectile.hpp"

namespace crater {

struct EnergyBreakdown {
  double kinetic = 0.0;    // translational + rotational, grains and projectile
  double potential = 0.0;  // gravity, from the container bottom
  double elastic = 0.0;    // normal Hertz springs
  double total() const { return kinetic + potential + elastic; }
};

// What the energy is computed from: this rank's part of a simulated system
// (Simulation::mechanical_system()). The parts, not the Simulation, so that the Simulation's own
// health check can use this without the two headers including each other.
struct MechanicalSystem {
  const Particles& grains;
  const ProjectileState& projectile;
  const ContainerWalls& walls;
  const NeighborList& neighbors;
  const ContactModel& model;
  double gravity;  // g's magnitude; gravity points along −y
  const Communicator& comm;
};

// Of the whole system (all ranks' grains and the projectile); collective.
EnergyBreakdown mechanical_energy(const MechanicalSystem& system);
// Kinetic energy of all ranks' grains; collective.
double grain_kinetic_energy(const Particles& grains, const Communicator& comm);

}  // namespace crater
