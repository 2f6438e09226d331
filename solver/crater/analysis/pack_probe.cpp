#include "crater/analysis/pack_probe.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "crater/admission/time_step.hpp"
#include "crater/bed_preparation.hpp"
#include "crater/contact/hertz_estimates.hpp"
#include "crater/diagnostics/energy.hpp"
#include "crater/forces/contact_model.hpp"
#include "crater/simulation/simulation.hpp"

namespace crater {

namespace {

constexpr int kLatticeSide = 8;  // cells across the cylinder's diameter
constexpr int kLayers = 6;

// Radii in [r, r + spread] on a cubic lattice of the given spacing.
Particles agitated_lattice(double r, double spread, double density, double spacing, double speed) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double half = 0.5 * (kLatticeSide - 1);
  Particles g;
  for (int b = 0; b < kLayers; ++b) {
    for (int a = 0; a < kLatticeSide; ++a) {
      for (int c = 0; c < kLatticeSide; ++c) {
        const Vec3 x((a - half) * spacing, (b + 0.5) * spacing, (c - half) * spacing);
        if (std::hypot(x.x(), x.z()) > (half + 0.01) * spacing) continue;
        g.add(static_cast<std::int64_t>(g.size()), x, r + spread * unit(rng), density);
        const Vec3 direction(gauss(rng), gauss(rng), gauss(rng));
        g.velocity.back() = 0.5 * speed * direction.normalized();
      }
    }
  }
  return g;
}

}  // namespace

PackMeasurement elastic_pack_energy(const SceneConfig& scene, double speed, double time_step,
                                    double hertz_times) {
  SceneConfig elastic = scene;
  for (PairCoefficients* c :
       {&elastic.grain_grain, &elastic.grain_projectile, &elastic.grain_wall}) {
    *c = PairCoefficients{1.0, 0.0, 0.0};
  }
  const ContactModel model = ContactModel::from_scene(elastic);
  const double r = 0.5 * scene.size_distribution.front().diameter;
  const double m = sphere_mass(r, scene.grain_material.density);
  const HertzContact pair = hertz_contact(r, m, r, m, model.grain_grain);
  // Gaps of δ_max to 3 δ_max: closed in about one contact time (T_H ≈ 3 δ_max / v).
  const double overlap = hertz_peak_overlap(pair, speed);
  const double spacing = 2.0 * r + 3.0 * overlap;
  const double t_h = hertz_contact_time(pair.m_c, pair.r_c, pair.e_c, speed);

  SimulationSettings settings = simulation_settings(elastic, time_step);
  settings.gravity = Vec3::Zero();
  const double half = 0.5 * (kLatticeSide - 1);
  const ContainerWalls walls{0.0, (half + 0.5) * spacing, kLayers * spacing};
  Simulation sim(agitated_lattice(r, overlap, scene.grain_material.density, spacing, speed), walls,
                 model, settings);

  PackMeasurement out;
  const auto steps = static_cast<std::int64_t>(std::ceil(hertz_times * t_h / time_step));
  const std::int64_t sample = std::max<std::int64_t>(1, steps / 200);
  double contact_steps = 0.0;
  try {
    const double start =
        mechanical_energy(sim.mechanical_system()).total();  // no contacts yet: all kinetic
    double e = start;
    for (std::int64_t k = 0; k < steps; ++k) {
      sim.step();
      contact_steps += static_cast<double>(sim.last_contacts().contacts);
      if ((k + 1) % sample != 0 && k + 1 != steps) continue;
      e = mechanical_energy(sim.mechanical_system()).total();
      out.energy_drift = std::max(out.energy_drift, std::abs(e - start) / start);
    }
    out.energy_change = (e - start) / start;
  } catch (const NumericalInstability& err) {
    out.failure = err.what();
  }
  out.collisions_per_grain =
      contact_steps * time_step / t_h / static_cast<double>(sim.grains().size());
  out.peak_overlap_ratio = sim.largest_overlap_ratio();
  return out;
}

}  // namespace crater
