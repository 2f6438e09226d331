// Small builders shared by the engine tests: materials, contact models and simulations of a
// few spheres, so each test states only what it checks.
#pragma once

#include <cmath>
#include <optional>
#include <random>

#include "crater/forces/contact_model.hpp"
#include "crater/simulation/simulation.hpp"
#include "crater/state/scene_config.hpp"

namespace crater::testing {

inline const Material kSand{1e8, 0.3, 2600.0};
inline const Material kSteel{2e11, 0.3, 7865.0};

inline ContactModel uniform_model(const Material& grain, const Material& wall, PairCoefficients c,
                                  const ContactSubModels& forms = {}) {
  return ContactModel{make_contact_parameters(grain, grain, c, forms),
                      make_contact_parameters(grain, grain, c, forms),
                      make_contact_parameters(grain, wall, c, forms)};
}

// The engine tests' small bed: 2200 soft polydisperse grains (1.5–3.5 mm) in a 45 mm
// container, settled at the given friction, for a 5 cm drop.
inline SceneConfig small_bed_scene(double settling_friction) {
  SceneConfig s;
  s.grain_material = {1e7, 0.3, 2600};
  s.projectile.material = {2e10, 0.3, 7865};
  s.size_distribution = {{0.0015, 50}, {0.002, 300}, {0.0025, 1500}, {0.003, 300}, {0.0035, 50}};
  s.container = {0.045, 0.12};
  s.bed.seed = 3;
  s.bed.settling_friction = settling_friction;
  s.projectile.drop_height = 0.05;
  return s;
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

// 400 polydisperse sand grains (0.6–1.4 mm) on a loose lattice (spacing 1.6 mm, more than the
// largest diameter) inside a 5 mm radius, with random velocities: the start of a small pour.
inline Particles loose_lattice_heap(unsigned seed = 11) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Particles g;
  for (int layer = 0; g.size() < 400; ++layer) {
    for (int a = -3; a <= 3; ++a) {
      for (int c = -3; c <= 3; ++c) {
        const Vec3 x(1.6e-3 * a, 1e-3 + 1.6e-3 * layer, 1.6e-3 * c);
        if (x.x() * x.x() + x.z() * x.z() > 5e-3 * 5e-3 || g.size() >= 400) continue;
        g.add(static_cast<std::int64_t>(g.size()), x, 0.5e-3 * (0.6 + 0.8 * unit(rng)), 2600);
        g.velocity.back() = Vec3(unit(rng) - 0.5, -unit(rng), unit(rng) - 0.5) * 0.2;
      }
    }
  }
  return g;
}

// Hertz duration of a head-on collision of two equal spheres (radius r, material m) at speed v.
inline double equal_sphere_hertz_time(double r, const Material& m, double v) {
  const double mass = m.density * 4.0 / 3.0 * M_PI * r * r * r;
  const double e_c = 1.0 / (2.0 * (1.0 - m.poisson_ratio * m.poisson_ratio) / m.youngs_modulus);
  return 2.87 * std::pow((0.5 * mass) * (0.5 * mass) / (0.5 * r * e_c * e_c * v), 0.2);
}

}  // namespace crater::testing
