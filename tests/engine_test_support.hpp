// Small builders shared by the engine tests: materials, contact models and simulations of a
// few spheres, so each test states only what it checks.
#pragma once

#include <cmath>
#include <optional>

#include "crater/forces/contact_model.hpp"
#include "crater/simulation.hpp"

namespace crater::testing {

inline const Material kSand{1e8, 0.3, 2600.0};
inline const Material kSteel{2e11, 0.3, 7865.0};

inline ContactModel uniform_model(const Material& grain, const Material& wall, PairCoefficients c) {
  return ContactModel{make_contact_parameters(grain, grain, c), make_contact_parameters(grain, grain, c),
                      make_contact_parameters(grain, wall, c)};
}

// A container so large that only the contacts a test sets up happen.
inline ContainerWalls far_walls() { return ContainerWalls{-10.0, 10.0, std::nullopt}; }

inline SimulationSettings settings(double dt, double gravity = 0.0, double skin = 1e-4) {
  SimulationSettings s;
  s.time_step = dt;
  s.gravity = Vec3(0.0, -gravity, 0.0);
  s.skin = skin;
  s.max_overlap_fraction = 0.9;
  return s;
}

// Hertz duration of a head-on collision of two equal spheres (radius r, material m) at speed v.
inline double equal_sphere_hertz_time(double r, const Material& m, double v) {
  const double mass = m.density * 4.0 / 3.0 * M_PI * r * r * r;
  const double e_c = 1.0 / (2.0 * (1.0 - m.poisson_ratio * m.poisson_ratio) / m.youngs_modulus);
  return 2.87 * std::pow((0.5 * mass) * (0.5 * mass) / (0.5 * r * e_c * e_c * v), 0.2);
}

}  // namespace crater::testing
