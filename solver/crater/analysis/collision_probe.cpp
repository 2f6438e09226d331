#include "crater/analysis/collision_probe.hpp"

#include <cmath>
#include <optional>

#include "crater/admission/time_step.hpp"
#include "crater/bed_preparation.hpp"
#include "crater/forces/contact_model.hpp"
#include "crater/simulation/simulation.hpp"

namespace crater {

namespace {

// Signed gap along x between the grain (id 0, on the −x side) and what it strikes, and their
// relative x velocity (positive when separating).
struct AxialState {
  double gap;
  double separating_speed;
};

AxialState axial_state(const Simulation& sim, CollisionTarget target) {
  const Particles& g = sim.grains();
  if (target == CollisionTarget::kGrain) {
    return {g.position[1].x() - g.position[0].x() - g.radius[0] - g.radius[1],
            g.velocity[1].x() - g.velocity[0].x()};
  }
  const ProjectileState& p = sim.projectile();
  return {p.position.x() - g.position[0].x() - g.radius[0] - p.radius,
          p.velocity.x() - g.velocity[0].x()};
}

Simulation collision_setup(const SceneConfig& scene, CollisionTarget target, double speed,
                           double time_step, double phase) {
  const double r = 0.5 * scene.size_distribution.front().diameter;
  const double rho = scene.grain_material.density;
  const double start_gap = phase * speed * time_step;
  SimulationSettings settings = simulation_settings(scene, time_step);
  settings.gravity = Vec3::Zero();
  const ContainerWalls far{-1e3 * r, 1e3 * r, std::nullopt};
  Particles g;
  if (target == CollisionTarget::kGrain) {
    g.add(0, Vec3(-r - 0.5 * start_gap, 0, 0), r, rho);
    g.add(1, Vec3(r + 0.5 * start_gap, 0, 0), r, rho);
    g.velocity[0] = Vec3(0.5 * speed, 0, 0);
    g.velocity[1] = Vec3(-0.5 * speed, 0, 0);
    return Simulation(g, far, ContactModel::from_scene(scene), settings);
  }
  ProjectileState p =
      ProjectileState::make(scene.projectile.diameter, scene.projectile.material.density);
  g.add(0, Vec3(-p.radius - r - start_gap, 0, 0), r, rho);
  g.velocity[0] = Vec3(speed, 0, 0);
  Simulation sim(g, far, ContactModel::from_scene(scene), settings);
  sim.set_projectile(p);
  return sim;
}

// Steps to allow for approach and contact: ten undamped Hertz durations of the pair.
std::int64_t step_budget(const Simulation& sim, CollisionTarget target, double speed) {
  const Particles& g = sim.grains();
  const double m = g.mass[0], r = g.radius[0];
  const ContactModel& model = sim.model();
  const bool grain = target == CollisionTarget::kGrain;
  const double big_m = grain ? m : sim.projectile().mass;
  const double big_r = grain ? r : sim.projectile().radius;
  const double e_c =
      grain ? model.grain_grain.effective_youngs : model.grain_projectile.effective_youngs;
  const double t_h =
      hertz_contact_time(m * big_m / (m + big_m), r * big_r / (r + big_r), e_c, speed);
  return 2 + static_cast<std::int64_t>(std::ceil(10.0 * t_h / sim.time_step()));
}

}  // namespace

CollisionMeasurement head_on_collision(const SceneConfig& scene, CollisionTarget target,
                                       double speed, double time_step, double phase) {
  Simulation sim = collision_setup(scene, target, speed, time_step, phase);
  CollisionMeasurement out;
  const std::int64_t budget = step_budget(sim, target, speed);
  try {
    bool touched = false;
    for (std::int64_t k = 0; k < budget && !out.separated; ++k) {
      sim.step();
      const AxialState s = axial_state(sim, target);
      touched = touched || s.gap < 0.0;
      if (touched && s.gap > 0.0) {
        out.separated = true;
        out.restitution = s.separating_speed / speed;
      }
    }
    const int check = sim.settings().health_check_interval;
    while (out.separated && sim.step_count() % check != 0) sim.step();
  } catch (const NumericalInstability& e) {
    out.failure = e.what();
  }
  out.peak_overlap_ratio = sim.largest_overlap_ratio();
  return out;
}

}  // namespace crater
