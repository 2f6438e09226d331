#include "crater/bed_preparation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "crater/diagnostics/energy.hpp"
#include "crater/diagnostics/height_map.hpp"
#include "crater/diagnostics/run_accounting.hpp"
#include "crater/diagnostics/solid_fraction.hpp"
#include "crater/random_insertion.hpp"
#include "crater/stop_signal.hpp"
#include "crater/time_step.hpp"

namespace crater {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Runs until the mean kinetic energy per grain drops below ratio × m̄ g d̄ (checked every
// millisecond of simulated time, not before min_time) or max_time passes. Returns whether it did.
bool run_until_calm(Simulation& sim, const std::string& phase, double min_time, double max_time,
                    double ratio, const ProgressCallback& progress, Clock::time_point t0) {
  const GrainStatistics s = grain_statistics(sim);
  const double threshold =
      ratio * s.m_mean * (-sim.settings().gravity.y()) * s.d_mean * static_cast<double>(s.count);
  const auto check_every = std::max<std::int64_t>(1, std::llround(1e-3 / sim.time_step()));
  const double start = sim.time();
  while (sim.time() - start < max_time) {
    sim.run(check_every);
    throw_if_stop_requested(sim.comm(), phase.c_str());
    const double elapsed = sim.time() - start;
    const double ke = grain_kinetic_energy(sim);
    if (progress && sim.step_count() % (50 * check_every) == 0) {
      std::ostringstream m;
      m << "kinetic energy " << ke << " J (calm below " << threshold << " J)";
      progress({phase, sim.step_count(), elapsed, seconds_since(t0), elapsed / max_time, m.str()});
    }
    if (elapsed >= min_time && ke < threshold) return true;
  }
  return false;
}

// The lowest top of the grain columns that cover the bed away from the wall: above it the
// surface is not flat, so grains with centres above it are deleted.
double lowest_flat_height(const Simulation& sim, double container_radius, double cell,
                          double wall_margin) {
  const Grid2D grid = column_grid(container_radius, cell);
  const std::vector<double> tops =
      surface_height_map(sim.grains(), grid, container_radius - wall_margin, sim.comm());
  double lowest = std::numeric_limits<double>::infinity();
  for (double t : tops) {
    if (!std::isnan(t)) lowest = std::min(lowest, t);
  }
  return lowest;
}

}  // namespace

BedLevels measure_bed_levels(const Particles& grains, double bottom, double container_radius,
                             double top_guess, const GrainStatistics& s, const Communicator& comm) {
  const double region = 0.5 * container_radius;
  const SolidFractionProfile profile =
      solid_fraction_profile(grains, region, bottom, top_guess + s.d_max, 0.1 * s.d_min, comm);
  // Bulk: away from the bottom and from the rough top by two large grains each.
  const double bulk_low = bottom + 2.0 * s.d_max;
  const double bulk_guess = mean_solid_fraction(profile, bulk_low, top_guess - 2.0 * s.d_max);
  BedLevels levels;
  levels.surface = half_bulk_surface(profile, bulk_guess, bulk_low);
  levels.packing_fraction = mean_solid_fraction(profile, bulk_low, levels.surface - 2.0 * s.d_max);
  return levels;
}

DomainDecomposition scene_decomposition(const SceneConfig& scene, const Communicator& comm) {
  return DomainDecomposition::grid(comm.size(), comm.rank(), 0.5 * scene.container.diameter);
}

DomainDecomposition impact_decomposition(const SceneConfig& scene, const Communicator& comm) {
  return scene_decomposition(scene, comm).with_rebalancing(kImpactRebalanceEvery);
}

namespace {

// The surface and φ of the simulation's bed as it stands (measure_bed_levels from its bottom
// wall and its highest grain top).
BedLevels levels_now(const Simulation& sim, double container_radius) {
  double top = -INFINITY;
  for (std::size_t i = 0; i < sim.grains().owned(); ++i) {
    top = std::max(top, sim.grains().position[i].y() + sim.grains().radius[i]);
  }
  return measure_bed_levels(sim.grains(), sim.walls().bottom, container_radius, sim.comm().max(top),
                            grain_statistics(sim), sim.comm());
}

// Step 0: every rank draws the same random bed and keeps its own part of it, in the container
// with the settling friction.
Simulation inserted_bed(const SceneConfig& scene, double dt, const Communicator& comm,
                        std::int64_t& inserted) {
  const DomainDecomposition domain = scene_decomposition(scene, comm);
  const Particles all = insert_random_grains(scene);
  inserted = static_cast<std::int64_t>(all.size());
  Particles grains;
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (domain.owns(all.position[i])) grains.append_from(all, i);
  }
  const ContainerWalls walls{0.0, 0.5 * scene.container.diameter, std::nullopt};
  ContactModel model = ContactModel::from_scene(scene);
  model.grain_grain.friction = scene.bed.settling_friction;
  return Simulation(std::move(grains), walls, model, simulation_settings(scene, dt), comm, domain);
}

// Step 3: trim above the lowest flat height, then relax again.
void trim_and_relax(Simulation& sim, const SceneConfig& scene, double dt,
                    const ProgressCallback& progress, Clock::time_point t0,
                    BedPreparationReport& rep) {
  const GrainStatistics s = grain_statistics(sim);
  rep.trim_height = lowest_flat_height(sim, 0.5 * scene.container.diameter, 2.0 * s.d_mean, s.d_max);
  std::vector<bool> keep(sim.grains().owned());
  for (std::size_t i = 0; i < keep.size(); ++i)
    keep[i] = sim.grains().position[i].y() <= rep.trim_height;
  rep.trimmed_grains =
      sim.comm().sum(static_cast<std::int64_t>(std::count(keep.begin(), keep.end(), false)));
  sim.keep_grains(keep);
  if (progress) {
    std::ostringstream m;
    m << "trimmed " << rep.trimmed_grains << " grains above y = " << rep.trim_height << " m";
    progress({"trim", sim.step_count(), sim.time(), seconds_since(t0), -1.0, m.str()});
  }
  sim.run(std::llround(scene.bed.relax_time / dt));
}

// The bed as it stands, with its levels measured and its surface already at y = 0.
PreparedBed bed_as_prepared(const Simulation& sim, const SceneConfig& scene,
                            const BedLevels& levels, std::int64_t inserted) {
  PreparedBed bed;
  bed.contacts = sim.active_contacts();
  bed.grains = sim.grains();
  bed.grains.drop_ghosts();
  bed.container = scene.container;
  bed.bottom_height = sim.walls().bottom;
  bed.packing_fraction = levels.packing_fraction;
  bed.settled_time = sim.time();
  bed.inserted_grains = inserted;
  bed.grain_youngs_modulus = scene.grain_material.youngs_modulus;
  bed.contact_law = scene.contact_law;
  return bed;
}

// The paper's preparation at the scene's own moduli (steps 1–4 of the header).
PreparedBed settle_trim_relax(const SceneConfig& scene, const ProgressCallback& progress,
                              BedPreparationReport& rep, const Communicator& comm) {
  const auto t0 = Clock::now();
  // Checked against the pour's collisions: the fastest grain falls the whole column.
  const double column = insertion_height(scene);
  const double g = scene.numerics.gravity;
  const TimeStepChoice dt = choose_bed_time_step(scene, std::sqrt(2.0 * g * column));
  rep.warnings = dt.warnings;

  if (progress) progress({"insert", 0, 0.0, 0.0, -1.0, "random insertion"});
  std::int64_t inserted = 0;
  Simulation sim = inserted_bed(scene, dt.time_step, comm, inserted);

  // 1. Fall and settle with the settling friction (it sets φ).
  const double fall_time = std::sqrt(2.0 * column / g);
  rep.settled = run_until_calm(sim, "settle", fall_time, scene.bed.max_settle_time,
                               scene.bed.settle_energy_ratio, progress, t0);
  rep.settle_time = sim.time();
  if (!rep.settled) {
    rep.warnings.push_back("bed did not reach the settle criterion within bed.max_settle_time");
  }
  // 2. Restore the true friction and relax.
  sim.model().grain_grain.friction = scene.grain_grain.friction;
  if (progress)
    progress({"relax", sim.step_count(), sim.time(), seconds_since(t0), -1.0, "friction restored"});
  sim.run(std::llround(scene.bed.relax_time / dt.time_step));
  throw_if_stop_requested(comm, "relax");

  if (scene.bed.trim) trim_and_relax(sim, scene, dt.time_step, progress, t0, rep);

  // 4. Measure the surface and φ; put the surface at y = 0.
  const BedLevels levels = levels_now(sim, 0.5 * scene.container.diameter);
  sim.shift_vertically(-levels.surface);
  if (scene.bed.target_packing_fraction > 0.0 &&
      std::abs(levels.packing_fraction - scene.bed.target_packing_fraction) > 0.01) {
    std::ostringstream w;
    w << "packing fraction " << levels.packing_fraction << " misses bed.target_packing_fraction "
      << scene.bed.target_packing_fraction << " (adjust bed.settling_friction)";
    rep.warnings.push_back(w.str());
  }
  rep.steps = sim.step_count();
  return bed_as_prepared(sim, scene, levels, inserted);
}

// The scene with its grains' and projectile's moduli × factor: bed.settling_stiffness_scale
// s < 1 settles the grains with moduli × s (a step √(1/s) longer), as the paper's own trick for
// steel, and stiffened() raises them to the true ones.
SceneConfig with_moduli_scaled(const SceneConfig& scene, double factor) {
  SceneConfig soft = scene;
  soft.grain_material.youngs_modulus *= factor;
  soft.projectile.material.youngs_modulus *= factor;
  return soft;
}

// The bed's grains and contacts in its container, in a simulation with `model` and the scene's
// settings at step dt.
Simulation simulation_of(const SceneConfig& scene, const PreparedBed& bed,
                         const ContactModel& model, double dt, const Communicator& comm) {
  ContainerWalls walls{bed.bottom_height, 0.5 * scene.container.diameter, std::nullopt};
  Simulation sim(bed.grains, walls, model, simulation_settings(scene, dt), comm,
                 scene_decomposition(scene, comm));
  sim.resume(bed.contacts);
  return sim;
}

// The bed with the scene's moduli and law, relaxed for bed.relax_time.
Simulation relaxation_of(const SceneConfig& scene, const PreparedBed& bed, double dt,
                         const Communicator& comm) {
  Simulation sim = simulation_of(scene, bed, ContactModel::from_scene(scene), dt, comm);
  sim.run(std::llround(scene.bed.relax_time / dt));
  throw_if_stop_requested(comm, "relax");
  return sim;
}

// `bed` with the simulation's grains (at rest) and contacts, and the scene's moduli and law.
PreparedBed bed_from(const Simulation& sim, const PreparedBed& bed, const SceneConfig& scene) {
  PreparedBed out = bed;
  out.grains = sim.grains();
  out.grains.drop_ghosts();
  for (auto& v : out.grains.velocity) v.setZero();
  for (auto& w : out.grains.angular_velocity) w.setZero();
  out.contacts = sim.active_contacts();
  out.bottom_height = sim.walls().bottom;
  out.grain_youngs_modulus = scene.grain_material.youngs_modulus;
  out.contact_law = scene.contact_law;
  return out;
}

// A bed settled softer, brought to the true moduli (it expands a little as its overlaps shrink),
// its surface put back at y = 0 and its φ measured again. Raising the moduli by 1/s at fixed
// overlaps multiplies every contact force by 1/s at once: the elastic energy set free (for
// paper_3x at s = 0.1, of order the bed's weight times a couple of millimetres) pops the bed,
// and bed.relax_time was too short for it to settle again (measured: the whole surface then sank
// 0.5 mm during the impact and no crater rim was found). So the moduli rise geometrically, at
// most ×2 per stage, over bed.relax_time at the true moduli' time step, and the bed then relaxes
// until calm by the settle's own criterion.
PreparedBed stiffened(const SceneConfig& scene, const PreparedBed& soft, double dt,
                      const ProgressCallback& progress, Clock::time_point t0,
                      const Communicator& comm) {
  const double scale = scene.bed.settling_stiffness_scale;
  Simulation sim = simulation_of(
      scene, soft, ContactModel::from_scene(with_moduli_scaled(scene, scale)), dt, comm);
  const int stages = std::max(1, static_cast<int>(std::ceil(-std::log2(scale) - 1e-9)));
  const auto steps_per_stage =
      std::max<std::int64_t>(1, std::llround(scene.bed.relax_time / dt / stages));
  for (int k = 1; k <= stages; ++k) {
    const double factor = k == stages ? 1.0 : scale * std::pow(1.0 / scale, double(k) / stages);
    sim.model() = ContactModel::from_scene(with_moduli_scaled(scene, factor));
    sim.run(steps_per_stage);
    throw_if_stop_requested(comm, "stiffen");
  }
  run_until_calm(sim, "stiffen", 0.0, scene.bed.max_settle_time, scene.bed.settle_energy_ratio,
                 progress, t0);
  const BedLevels levels = levels_now(sim, 0.5 * scene.container.diameter);
  sim.shift_vertically(-levels.surface);
  PreparedBed bed = bed_from(sim, soft, scene);
  bed.packing_fraction = levels.packing_fraction;
  bed.settled_time = soft.settled_time + sim.time();
  return bed;
}

}  // namespace

PreparedBed prepare_bed(const SceneConfig& scene, const ProgressCallback& progress,
                        BedPreparationReport* report, const Communicator& comm) {
  const auto t0 = Clock::now();
  BedPreparationReport local;
  BedPreparationReport& rep = report ? *report : local;
  if (scene.bed.settling_stiffness_scale >= 1.0) {
    PreparedBed bed = settle_trim_relax(scene, progress, rep, comm);
    rep.wall_seconds = seconds_since(t0);
    return bed;
  }
  const PreparedBed soft = settle_trim_relax(
      with_moduli_scaled(scene, scene.bed.settling_stiffness_scale), progress, rep, comm);
  const TimeStepChoice dt = plan_for(scene).time_step;
  if (progress)
    progress(
        {"stiffen", rep.steps, soft.settled_time, seconds_since(t0), -1.0, "to the true moduli"});
  PreparedBed bed = stiffened(scene, soft, dt.time_step, progress, t0, comm);
  rep.steps += std::llround((bed.settled_time - soft.settled_time) / dt.time_step);
  rep.wall_seconds = seconds_since(t0);
  return bed;
}

PreparedBed relaxed_with(const SceneConfig& scene, const PreparedBed& bed, double dt,
                         const Communicator& comm) {
  return bed_from(relaxation_of(scene, bed, dt, comm), bed, scene);
}

}  // namespace crater
