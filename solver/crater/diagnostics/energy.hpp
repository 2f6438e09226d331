// The mechanical energy of a simulated system, for the numerical health check (it cannot grow:
// contacts only dissipate and the walls do no work) and for the bed's settling criterion.
#pragma once

#include "crater/simulation.hpp"

namespace crater {

struct EnergyBreakdown {
  double kinetic = 0.0;    // translational + rotational, grains and projectile
  double potential = 0.0;  // gravity, from the container bottom
  double elastic = 0.0;    // normal Hertz springs
  double total() const { return kinetic + potential + elastic; }
};

// Of the whole system (all ranks' grains and the projectile); collective.
EnergyBreakdown mechanical_energy(const Simulation& sim);
// Kinetic energy of all ranks' grains; collective.
double grain_kinetic_energy(const Simulation& sim);

}  // namespace crater
