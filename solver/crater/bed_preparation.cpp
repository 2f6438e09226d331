#include "crater/bed_preparation.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "crater/admission/time_step.hpp"
#include "crater/bed_checkpoint.hpp"
#include "crater/bed_stepper.hpp"
#include "crater/bed_trim.hpp"
#include "crater/diagnostics/solid_fraction.hpp"
#include "crater/impact_checkpoint.hpp"
#include "crater/observers/stop_signal.hpp"
#include "crater/random_insertion.hpp"
#include "crater/simulation/run_accounting.hpp"

namespace crater {

using bed_steps::BedStepper;
using bed_steps::Clock;
using bed_steps::run_until_calm;
using bed_steps::seconds_since;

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

// The time step of a preparation at `scene`'s moduli, checked against the pour's collisions:
// the fastest grain falls the whole column.
TimeStepChoice pour_time_step(const SceneConfig& scene) {
  const double column = insertion_height(scene);
  return choose_bed_time_step(scene, std::sqrt(2.0 * scene.numerics.gravity * column));
}

// The paper's preparation at the scene's own moduli (steps 1–4 of the header), from the stage of
// the stepper's state on: a fresh preparation's inserted bed at settle, or a resumed one where
// its checkpoint was taken (`resumed`).
PreparedBed settle_trim_relax(const SceneConfig& scene, Simulation& sim, double dt, BedStepper& run,
                              const ProgressCallback& progress, bool resumed) {
  BedRunState& st = run.state();
  BedPreparationReport& rep = run.report();
  const std::int64_t relax_steps = std::llround(scene.bed.relax_time / dt);
  if (st.stage == BedStage::settle) {
    // 1. Fall and settle with the settling friction (it sets φ).
    const double fall_time = std::sqrt(2.0 * insertion_height(scene) / scene.numerics.gravity);
    rep.settled = run_until_calm(sim, run, "settle", fall_time, scene.bed.max_settle_time,
                                 scene.bed.settle_energy_ratio, progress, resumed);
    rep.settle_time = sim.time();
    if (!rep.settled) {
      rep.warnings.push_back("bed did not reach the settle criterion within bed.max_settle_time");
    }
    // 2. Restore the true friction and relax.
    sim.model().grain_grain.friction = scene.grain_grain.friction;
    if (progress) {
      progress({"relax", sim.step_count(), sim.time(), seconds_since(run.t0()), -1.0,
                "friction restored"});
    }
    st.stage = BedStage::relax;
    st.stage_end = sim.step_count() + relax_steps;
  }
  if (st.stage == BedStage::relax) {
    run.run_to(sim, st.stage_end);
    run.poll(sim.comm(), "relax");
    if (scene.bed.trim) {
      trim_to_flat(sim, scene, progress, run.t0(), rep);
      st.stage = BedStage::trim_relax;
      st.stage_end = sim.step_count() + relax_steps;
    }
  }
  if (st.stage == BedStage::trim_relax) run.run_to(sim, st.stage_end);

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
  return bed_as_prepared(sim, scene, levels, st.inserted);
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

// The stiffening's stages: the moduli rise at most ×2 per stage (stiffened, below).
int stiffening_stages(const SceneConfig& scene) {
  const double scale = scene.bed.settling_stiffness_scale;
  return std::max(1, static_cast<int>(std::ceil(-std::log2(scale) - 1e-9)));
}

// The model of stiffening stage k (1 … stiffening_stages): the moduli × a geometric factor from
// the settling scale up to exactly 1 at the last stage.
ContactModel stiffening_model(const SceneConfig& scene, int k) {
  const double scale = scene.bed.settling_stiffness_scale;
  const int stages = stiffening_stages(scene);
  const double factor = k == stages ? 1.0 : scale * std::pow(1.0 / scale, double(k) / stages);
  return ContactModel::from_scene(with_moduli_scaled(scene, factor));
}

// A bed settled softer, brought to the true moduli (it expands a little as its overlaps shrink),
// its surface put back at y = 0 and its φ measured again. Raising the moduli by 1/s at fixed
// overlaps multiplies every contact force by 1/s at once: the elastic energy set free (for
// paper_3x at s = 0.1, of order the bed's weight times a couple of millimetres) pops the bed,
// and bed.relax_time was too short for it to settle again (measured: the whole surface then sank
// 0.5 mm during the impact and no crater rim was found). So the moduli rise geometrically, at
// most ×2 per stage, over bed.relax_time at the true moduli' time step, and the bed then relaxes
// until calm by the settle's own criterion.
PreparedBed stiffened(const SceneConfig& scene, Simulation& sim, BedStepper& run,
                      const ProgressCallback& progress, bool resumed) {
  BedRunState& st = run.state();
  const int stages = stiffening_stages(scene);
  const auto steps_per_stage =
      std::max<std::int64_t>(1, std::llround(scene.bed.relax_time / sim.time_step() / stages));
  if (st.stage == BedStage::stiffen) {
    // A resumed stage has its model and its end already.
    for (int k = resumed ? st.stiffen_stage : 1; k <= stages; ++k, resumed = false) {
      if (!resumed) {
        sim.model() = stiffening_model(scene, k);
        st.stiffen_stage = k;
        st.stage_end = sim.step_count() + steps_per_stage;
      }
      run.run_to(sim, st.stage_end);
      run.poll(sim.comm(), "stiffen");
    }
    st.stage = BedStage::stiffen_calm;
  }
  run_until_calm(sim, run, "stiffen", 0.0, scene.bed.max_settle_time, scene.bed.settle_energy_ratio,
                 progress, resumed);
  const BedLevels levels = levels_now(sim, 0.5 * scene.container.diameter);
  sim.shift_vertically(-levels.surface);
  // What bed_from keeps of the soft bed: the rest is the simulation's or the scene's.
  PreparedBed soft;
  soft.container = scene.container;
  soft.inserted_grains = st.inserted;
  PreparedBed bed = bed_from(sim, soft, scene);
  bed.packing_fraction = levels.packing_fraction;
  bed.settled_time = st.soft_settled_time + sim.time();
  return bed;
}

// The stiffening to its end, and the report's steps and wall time with it.
PreparedBed finish_stiffened(const SceneConfig& scene, Simulation& sim, BedStepper& run,
                             const ProgressCallback& progress, bool resumed) {
  PreparedBed bed = stiffened(scene, sim, run, progress, resumed);
  BedPreparationReport& rep = run.report();
  rep.steps += std::llround((bed.settled_time - run.state().soft_settled_time) / sim.time_step());
  rep.wall_seconds = seconds_since(run.t0());
  return bed;
}

// The soft bed settled by settle_trim_relax, stiffened to the scene's moduli.
PreparedBed stiffen_from(const SceneConfig& scene, const PreparedBed& soft, BedStepper& run,
                         const ProgressCallback& progress, const Communicator& comm) {
  const TimeStepChoice dt = plan_for(scene).time_step;
  if (progress) {
    progress({"stiffen", run.report().steps, soft.settled_time, seconds_since(run.t0()), -1.0,
              "to the true moduli"});
  }
  BedRunState& st = run.state();
  st.stage = BedStage::stiffen;
  st.stiffen_stage = 0;
  st.soft_settled_time = soft.settled_time;
  const double scale = scene.bed.settling_stiffness_scale;
  Simulation sim = simulation_of(
      scene, soft, ContactModel::from_scene(with_moduli_scaled(scene, scale)), dt.time_step, comm);
  return finish_stiffened(scene, sim, run, progress, false);
}

// The scene the grains settle with: the scene itself, or its softer version.
SceneConfig settling_scene(const SceneConfig& scene) {
  const double scale = scene.bed.settling_stiffness_scale;
  return scale >= 1.0 ? scene : with_moduli_scaled(scene, scale);
}

// The contact model in force at the checkpoint's stage (`scene` the stage's own: the settling
// scene before the stiffening), set as the uninterrupted preparation had set it.
ContactModel model_at(const SceneConfig& scene, const BedRunState& st) {
  if (st.stage == BedStage::stiffen) return stiffening_model(scene, st.stiffen_stage);
  if (st.stage == BedStage::stiffen_calm) return stiffening_model(scene, stiffening_stages(scene));
  ContactModel model = ContactModel::from_scene(scene);
  model.grain_grain.friction = scene.bed.settling_friction;
  if (st.stage != BedStage::settle) model.grain_grain.friction = scene.grain_grain.friction;
  return model;
}

// This rank's part of the checkpoint's simulation, built as it was at its step's rebuild.
Simulation restored_simulation(const ImpactCheckpoint& c, const BedRunState& st,
                               const SceneConfig& scene, double dt, const Communicator& comm) {
  const DomainDecomposition domain = scene_decomposition(scene, comm);
  CheckpointPart part = checkpoint_part(c, comm, domain);
  const ContainerWalls walls{st.bottom_height, 0.5 * scene.container.diameter, std::nullopt};
  Simulation sim(std::move(part.grains), walls, model_at(scene, st), simulation_settings(scene, dt),
                 comm, domain);
  SimulationCounters counters = st.counters;
  counters.grain_steps = part.grain_steps;
  counters.awake_grain_steps = part.awake_grain_steps;
  sim.resume_at_rebuild(part.contacts, counters, c.ranks == comm.size());
  return sim;
}

void restore_report(const BedRunState& st, BedPreparationReport& rep) {
  rep.settle_time = st.settle_time, rep.settled = st.settled;
  rep.trim_height = st.trim_height, rep.trimmed_grains = st.trimmed_grains;
  rep.steps = st.steps, rep.warnings = st.warnings;
}

}  // namespace

PreparedBed prepare_bed(const SceneConfig& scene, const ProgressCallback& progress,
                        BedPreparationReport* report, const Communicator& comm,
                        const BedCheckpoints* checkpoints) {
  BedPreparationReport local;
  BedPreparationReport& rep = report ? *report : local;
  BedRunState st;
  BedStepper run(checkpoints, scene, st, rep, Clock::now());
  const SceneConfig settling = settling_scene(scene);
  const TimeStepChoice dt = pour_time_step(settling);
  rep.warnings = dt.warnings;
  if (progress) progress({"insert", 0, 0.0, 0.0, -1.0, "random insertion"});
  Simulation sim = inserted_bed(settling, dt.time_step, comm, st.inserted);
  const PreparedBed bed = settle_trim_relax(settling, sim, dt.time_step, run, progress, false);
  if (scene.bed.settling_stiffness_scale < 1.0)
    return stiffen_from(scene, bed, run, progress, comm);
  rep.wall_seconds = seconds_since(run.t0());
  return bed;
}

BedRunState bed_checkpoint_state(const ImpactCheckpoint& checkpoint) {
  if (checkpoint.phase == "impact") throw std::runtime_error("an impact's checkpoint, not a bed's");
  BedRunState st = unpack_bed_state(checkpoint.run_state);
  // The byte record's layout and the stages belong to the engine that wrote them.
  if (st.engine_version != CRATER_VERSION) {
    throw std::runtime_error("the bed checkpoint was written by crater " + st.engine_version +
                             ", this is " + CRATER_VERSION + ": it cannot be resumed here");
  }
  return st;
}

PreparedBed resume_bed(const SceneConfig& scene, const ImpactCheckpoint& checkpoint,
                       const ProgressCallback& progress, BedPreparationReport* report,
                       const Communicator& comm, const BedCheckpoints* checkpoints) {
  BedRunState st = bed_checkpoint_state(checkpoint);
  BedPreparationReport local;
  BedPreparationReport& rep = report ? *report : local;
  restore_report(st, rep);
  const auto t0 = Clock::now() - std::chrono::duration_cast<Clock::duration>(
                                     std::chrono::duration<double>(st.wall_seconds));
  BedStepper run(checkpoints, scene, st, rep, t0);
  if (st.stage == BedStage::stiffen || st.stage == BedStage::stiffen_calm) {
    Simulation sim =
        restored_simulation(checkpoint, st, scene, plan_for(scene).time_step.time_step, comm);
    return finish_stiffened(scene, sim, run, progress, true);
  }
  const SceneConfig settling = settling_scene(scene);
  const double dt = pour_time_step(settling).time_step;
  Simulation sim = restored_simulation(checkpoint, st, settling, dt, comm);
  const PreparedBed bed = settle_trim_relax(settling, sim, dt, run, progress, true);
  if (scene.bed.settling_stiffness_scale < 1.0)
    return stiffen_from(scene, bed, run, progress, comm);
  rep.wall_seconds = seconds_since(run.t0());
  return bed;
}

PreparedBed relaxed_with(const SceneConfig& scene, const PreparedBed& bed, double dt,
                         const Communicator& comm) {
  return bed_from(relaxation_of(scene, bed, dt, comm), bed, scene);
}

}  // namespace crater
