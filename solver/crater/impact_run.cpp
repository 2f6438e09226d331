#include "crater/impact_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "crater/bed_preparation.hpp"
#include "crater/contact/contact_forms.hpp"
#include "crater/diagnostics/crater_size.hpp"
#include "crater/diagnostics/granular_temperature.hpp"
#include "crater/diagnostics/height_map.hpp"
#include "crater/diagnostics/projectile_probe.hpp"
#include "crater/diagnostics/solid_fraction.hpp"
#include "crater/impact_checkpoint.hpp"
#include "crater/observers/observer_list.hpp"
#include "crater/observers/particle_frames.hpp"
#include "crater/observers/progress_reporter.hpp"
#include "crater/observers/run_guards.hpp"
#include "crater/observers/stop_criterion.hpp"
#include "crater/observers/stop_signal.hpp"
#include "crater/observers/temperature_sampler.hpp"
#include "crater/parallel/bed_distribution.hpp"
#include "crater/run_plan.hpp"
#include "crater/simulation/run_accounting.hpp"
#include "crater/simulation/simulation.hpp"

namespace crater {

namespace {

using Clock = std::chrono::steady_clock;

// Overlaps beyond this fraction of a radius make the Hertz law (small strain) questionable.
constexpr double kSoftGrainOverlap = 0.1;

// Height of the projectile's centre when it first touches a grain, falling along the vertical
// through (cx, cz).
double touch_height(const Particles& g, double projectile_radius, double cx, double cz,
                    const Communicator& comm) {
  double touch = -INFINITY;
  for (std::size_t i = 0; i < g.owned(); ++i) {
    const Vec3& x = g.position[i];
    const double reach = projectile_radius + g.radius[i];
    const double du = x.x() - cx, dv = x.z() - cz;
    const double axial_sq = du * du + dv * dv;
    if (axial_sq >= reach * reach) continue;
    touch = std::max(touch, x.y() + std::sqrt(reach * reach - axial_sq));
  }
  return comm.max(touch);
}

Grid2D temperature_grid(const SceneConfig& s, const PreparedBed& bed, double cell) {
  Grid2D grid;
  grid.cell = cell;
  const double radius = 0.5 * s.container.diameter;
  grid.nx = static_cast<int>(std::ceil(2.0 * radius / cell));
  grid.origin_u = -0.5 * cell * grid.nx;
  grid.origin_v = bed.bottom_height;
  // From the bottom to two projectile diameters above the surface (ejecta).
  grid.ny = static_cast<int>(std::ceil((2.0 * s.projectile.diameter - bed.bottom_height) / cell));
  return grid;
}

double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

bool moduli_differ(const PreparedBed& bed, const SceneConfig& scene) {
  const double e = scene.grain_material.youngs_modulus;
  return bed.grain_youngs_modulus > 0.0 && std::abs(bed.grain_youngs_modulus - e) > 1e-9 * e;
}

// What a form keeps in a contact's rolling history (the registry's): the angle spring an angle,
// the EPSD forms a torque.
bool rolling_history_is_angle(RollingModel m) {
  return rolling_form(m).history == HistoryQuantity::kAngle;
}

// A bed settled with another contact law keeps its structure but not its rolling springs when
// their kind differs: those restart from zero and the relaxation loads them again.
PreparedBed with_rolling_histories_released(const PreparedBed& bed, const SceneConfig& scene) {
  PreparedBed out = bed;
  if (rolling_history_is_angle(bed.contact_law.rolling) ==
      rolling_history_is_angle(scene.contact_law.rolling)) {
    return out;
  }
  for (PairContactRecord& c : out.contacts) c.history.rolling.setZero();
  for (ContactHistory& h : out.grains.bottom_history) h.rolling.setZero();
  for (ContactHistory& h : out.grains.side_history) h.rolling.setZero();
  return out;
}

// Relaxed first when it was settled with other moduli or another contact law.
bool needs_relaxation(const PreparedBed& bed, const SceneConfig& scene) {
  return moduli_differ(bed, scene) || bed.contact_law != scene.contact_law;
}

// Touching the surface above the impact point, moving down at V_p with the scene's spin.
ProjectileState starting_projectile(const SceneConfig& scene, const PreparedBed& bed, double v_p,
                                    const Communicator& comm) {
  ProjectileState p =
      ProjectileState::make(scene.projectile.diameter, scene.projectile.material.density);
  const double cx = scene.projectile.impact_x, cz = scene.projectile.impact_z;
  p.position = Vec3(cx, touch_height(bed.grains, p.radius, cx, cz, comm), cz);
  p.velocity = Vec3(0.0, -v_p, 0.0);
  p.angular_velocity = scene.projectile.spin;
  return p;
}

// What the result records before the run: the model, the warnings so far, the bed.
RunResult result_header(const SceneConfig& scene, const RunPlan& plan, const PreparedBed& bed,
                        bool relaxed, double projectile_mass) {
  RunResult result;
  result.engine_version = CRATER_VERSION;
  result.spec_json = scene.spec_json;
  result.warnings = plan.warnings;
  result.model = plan.model;
  result.model.bed_relaxed_to_model = relaxed;
  result.packing_fraction = bed.packing_fraction;
  result.bed_height = -bed.bottom_height;
  result.container_diameter = scene.container.diameter;
  result.projectile_diameter = scene.projectile.diameter;
  result.projectile_mass = projectile_mass;
  return result;
}

// The output grids (cells from the grains' mean size unless the spec gives them), the initial
// height map and the first frame. Returns the radius the height maps are read within.
double record_initial_state(RunResult& result, const Simulation& sim, const SceneConfig& scene,
                            const PreparedBed& bed, const GrainStatistics& sizes) {
  const Communicator& comm = sim.comm();
  const double radius = 0.5 * scene.container.diameter;
  const double map_cell = scene.outputs.height_map_cell_size > 0
                              ? scene.outputs.height_map_cell_size
                              : 2.0 * sizes.d_mean;
  const double field_cell =
      scene.outputs.field_cell_size > 0 ? scene.outputs.field_cell_size : 3.0 * sizes.d_mean;
  const double map_radius = radius - sizes.d_max;
  result.height_maps.grid = column_grid(radius, map_cell);
  result.height_maps.initial =
      surface_height_map(sim.grains(), result.height_maps.grid, map_radius, comm);
  result.temperature.grid = temperature_grid(scene, bed, field_cell);
  result.snapshots.push_back(gather_snapshot(comm, sim.grains(), 0, 0.0));
  // Within 2 D_p of the surface, but not below the bottom of a shallow bed.
  const double d_p = scene.projectile.diameter;
  const double depth = std::min(2.0 * d_p, -bed.bottom_height);
  result.packing_fraction_surface = near_surface_packing_fraction(
      sim.grains(), scene.projectile.impact_x, scene.projectile.impact_z, d_p, 0.0, depth,
      0.1 * sizes.d_min, comm);
  return map_radius;
}

// A run that ends SUCCEEDED may still have measured nothing: the projectile resting above the
// surface it struck (δ ≤ 0, e.g. a bed that kept settling under it) or no crater in the profile.
// Each gets a warning in the summary, which the clients show beside the numbers.
void warn_if_physically_empty(RunResult& result) {
  const ImpactObservables& o = result.observables;
  if (!(o.penetration_depth > 0.0)) {
    std::ostringstream w;
    w << "physically empty: the penetration depth is " << 1e3 * o.penetration_depth
      << " mm (the projectile rests at or above the surface it struck; the bed may have settled "
         "under it: check bed.settling_friction and the bed's relaxation)";
    result.warnings.push_back(w.str());
  }
  if (!(o.crater_diameter > 0.0)) {
    result.warnings.push_back(
        "physically empty: no crater (D_c = 0: the height-change profile has no rim)");
  }
}

// The final height map and frame, the projectile's observables and the crater's size.
void record_final_state(RunResult& result, const Simulation& sim, const SceneConfig& scene,
                        const ProjectileProbe& probe, double v_p, double map_radius,
                        StopReason reason) {
  const Communicator& comm = sim.comm();
  const Vec3& x = sim.projectile().position;
  result.temperature.plane_z = x.z();
  result.height_maps.final =
      surface_height_map(sim.grains(), result.height_maps.grid, map_radius, comm);
  if (result.snapshots.back().step != sim.step_count()) {  // not already a periodic frame
    result.snapshots.push_back(gather_snapshot(comm, sim.grains(), sim.step_count(), sim.time()));
  }
  result.kinematics = probe.samples();
  result.observables =
      projectile_observables(probe, v_p, scene.numerics.gravity, scene.outputs.acceleration_window);
  result.observables.came_to_rest = reason != StopReason::kTimeLimit;
  result.crater_profile = azimuthal_profile(result.height_maps, x.x(), x.z(), map_radius);
  crater_diameters(result.crater_profile, map_radius, result.observables);
  bounded_crater_diameters(result.crater_profile, 0.5 * scene.container.diameter,
                           result.observables);
  warn_if_physically_empty(result);
}

// Grains and work per rank: the largest over the mean (1 is perfect balance); collective.
void record_balance(RunStatistics& st, const Simulation& sim) {
  const Communicator& comm = sim.comm();
  const double work = sim.step_times().forces + sim.step_times().lists;
  double balance[4] = {static_cast<double>(sim.grains().owned()), work,
                       static_cast<double>(sim.grains().owned()), work};
  comm.max(balance, 2);
  comm.sum(balance + 2, 2);
  st.grain_imbalance = balance[0] / (balance[2] / comm.size());
  st.compute_imbalance = balance[3] > 0.0 ? balance[1] / (balance[3] / comm.size()) : 1.0;
}

void record_statistics(RunResult& result, const Simulation& sim, std::int64_t grains,
                       Clock::time_point t0, double cpu0, StopReason reason) {
  RunStatistics& st = result.statistics;
  st.grains = grains;
  st.steps = sim.step_count();
  st.time_step = sim.time_step();
  st.simulated_time = sim.time();
  st.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  st.particle_steps_per_second =
      static_cast<double>(st.grains) * static_cast<double>(st.steps) / st.wall_seconds;
  st.neighbor_rebuilds = sim.list_rebuilds();
  st.stop_reason = stop_reason_text(reason);
  st.max_overlap_ratio = sim.largest_overlap_ratio();
  st.cpu_seconds = sim.comm().sum(process_cpu_seconds() - cpu0);
  result.model.awake_fraction = awake_fraction(sim);
  st.ranks = sim.comm().size();
  record_balance(st, sim);
  if (st.max_overlap_ratio > kSoftGrainOverlap) {
    std::ostringstream w;
    w << "the largest contact overlap reached " << 100.0 * st.max_overlap_ratio
      << " % of a grain radius: Hertz contacts assume small overlaps, so the grains are too soft "
         "for this impact speed (raise materials.grain.youngs_modulus or lower the speed)";
    result.warnings.push_back(w.str());
  }
}

// Checkpoints of a running impact (checkpoint.hpp): after a step that rebuilt the lists, when
// the sink's interval has passed on rank 0's clock or a stop signal arrived (polled as
// poll_stop_signal does); after the one on a signal the run stops with RunStopped.
class Checkpointer {
 public:
  using Capture = std::function<ImpactRunState(const Simulation&)>;
  Checkpointer(const CheckpointSink& sink, std::string spec_json, Capture capture)
      : sink_(sink), spec_json_(std::move(spec_json)), capture_(std::move(capture)) {}
  void operator()(const Simulation& sim) {
    const Communicator& comm = sim.comm();
    stop_.poll(sim);
    if (stop_.requested() ? !stop_.checkpoint_due(sim) : !sim.rebuilt_in_last_step()) return;
    const double waited = std::chrono::duration<double>(Clock::now() - last_).count();
    if (!stop_.requested() && comm.max(waited >= sink_.interval ? 1.0 : 0.0) == 0.0) return;
    const auto gather_start = Clock::now();
    const ImpactCheckpoint c = gather_checkpoint(sim, capture_(sim), spec_json_);
    const double gathered = std::chrono::duration<double>(Clock::now() - gather_start).count();
    if (comm.is_root()) sink_.save(c, gathered);
    last_ = Clock::now();
    if (stop_.requested()) {
      stop_after_checkpoint(comm, "stopped by a signal during impact, checkpoint at step " +
                                      std::to_string(sim.step_count()));
    }
  }

 private:
  const CheckpointSink& sink_;
  std::string spec_json_;
  Capture capture_;
  Clock::time_point last_ = Clock::now();
  StopRequest stop_;
};

// The impact's observers, restored from `st` when resuming, run until the stop rule holds;
// then the final records. `st` holds the result so far and what the records need.
RunResult observe_impact(const RunPlan& plan, Simulation& sim, ImpactRunState& st, bool resumed,
                         const ImpactListener& listener, const CheckpointSink& sink,
                         Clock::time_point t0, double cpu0) {
  const SceneConfig& scene = plan.scene;
  RunResult& result = st.result;
  ProjectileProbe probe(scene.outputs.kinematics_interval, sim.settings().gravity);
  StopCriterion stop(plan.stop);
  TemperatureSampler theta(result.temperature, listener.temperature);
  ProgressReporter progress(listener.progress, listener.kinematics, probe, plan.stop,
                            st.impact_speed, stop, t0);
  const double report_every = scene.outputs.progress_interval;
  ObserverList before, after;
  before.add(Trigger::every_interval(scene.outputs.field_interval, 0.0, 1e-12), std::ref(theta));
  // With checkpoints, the checkpointer polls for a stop signal (it stops after its checkpoint).
  if (!sink.enabled()) after.add(Trigger::every_steps(kStopPollSteps), poll_stop_signal);
  after.add(Trigger::every_step(), guard_bottom);
  after.add(Trigger::every_step(), [&probe](const Simulation& s) {
    probe.observe(s.projectile(), s.time(), s.step_count());
  });
  after.add(Trigger::every_interval(report_every, report_every), std::ref(progress));
  add_particle_frames(after, scene.outputs.frame_interval, result.snapshots);
  after.add(Trigger::every_step(), std::ref(stop));
  // Taken after every other observer of its step, so their state is the step's end.
  const auto capture = [&](const Simulation& s) {
    ImpactRunState c = st;  // the result so far, the impact speed, map radius, grain count
    c.counters = s.counters();
    c.projectile = s.projectile();
    c.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    c.cpu_seconds = s.comm().sum(process_cpu_seconds() - cpu0);
    c.probe = probe.state();
    c.below_since = stop.below_since();
    c.reported_samples = progress.reported_samples();
    c.before_triggers = before.trigger_state();
    c.after_triggers = after.trigger_state();
    return c;
  };
  if (sink.enabled()) {
    after.add(Trigger::every_step(), Checkpointer(sink, scene.spec_json, capture));
  }
  if (resumed) {
    probe.restore(st.probe);
    stop.set_below_since(st.below_since);
    progress.set_reported_samples(st.reported_samples);
    before.restore_trigger_state(st.before_triggers);
    after.restore_trigger_state(st.after_triggers);
  }
  run_observed(sim, before, after, [&stop] { return stop.reached(); });

  record_final_state(result, sim, scene, probe, st.impact_speed, st.map_radius, stop.reason());
  progress.finish(result.kinematics);
  record_statistics(result, sim, st.grain_count, t0, cpu0, stop.reason());
  return std::move(result);
}

}  // namespace

// The phases: the bed (relaxed to the scene's law if needed), the projectile touching it, the
// initial records, the steps with their observers until the stop criterion holds, the final
// records.
RunResult run_impact(const RunPlan& plan, const PreparedBed& bed_in, const ImpactListener& listener,
                     const Communicator& comm, const CheckpointSink& checkpoints) {
  const auto t0 = Clock::now();
  const SceneConfig& scene = plan.scene;
  const double v_p = plan.impact_speed;
  const double dt = plan.time_step.time_step;
  const bool relax_first = needs_relaxation(bed_in, scene);
  const PreparedBed bed =
      relax_first ? relaxed_with(scene, with_rolling_histories_released(bed_in, scene), dt, comm)
                  : bed_in;
  const double cpu0 = process_cpu_seconds();
  const ContainerWalls walls{bed.bottom_height, 0.5 * scene.container.diameter, std::nullopt};
  Simulation sim(bed.grains, walls, ContactModel::from_scene(scene), plan.impact, comm,
                 impact_decomposition(scene, comm));
  sim.resume(bed.contacts);
  sim.set_projectile(starting_projectile(scene, bed, v_p, comm));
  ImpactRunState st;
  st.result = result_header(scene, plan, bed, relax_first, sim.projectile().mass);
  const GrainStatistics sizes = grain_statistics(sim);
  st.map_radius = record_initial_state(st.result, sim, scene, bed, sizes);
  st.bottom_height = bed.bottom_height;
  st.impact_speed = v_p;
  st.grain_count = sizes.count;
  return observe_impact(plan, sim, st, false, listener, checkpoints, t0, cpu0);
}

// The simulation as the checkpoint left it (this rank's grains and histories, the counters
// that make its next list build the one the run would have made), then the same observers.
RunResult resume_impact(const RunPlan& plan, const ImpactCheckpoint& checkpoint,
                        const ImpactListener& listener, const Communicator& comm,
                        const CheckpointSink& checkpoints) {
  const SceneConfig& scene = plan.scene;
  ImpactRunState st = unpack_run_state(checkpoint.run_state);
  // The byte record's layout and the observers' order belong to the engine that wrote them.
  if (st.result.engine_version != CRATER_VERSION) {
    throw std::runtime_error("the checkpoint was written by crater " + st.result.engine_version +
                             ", this is " + CRATER_VERSION + ": it cannot be resumed here");
  }
  const auto t0 = Clock::now() - std::chrono::duration_cast<Clock::duration>(
                                     std::chrono::duration<double>(st.wall_seconds));
  // The CPU time before the checkpoint (summed over its ranks) counts once, on rank 0.
  const double cpu0 = process_cpu_seconds() - (comm.is_root() ? st.cpu_seconds : 0.0);
  const DomainDecomposition domain = impact_decomposition(scene, comm);
  CheckpointPart part = checkpoint_part(checkpoint, comm, domain);
  const ContainerWalls walls{st.bottom_height, 0.5 * scene.container.diameter, std::nullopt};
  Simulation sim(std::move(part.grains), walls, ContactModel::from_scene(scene), plan.impact, comm,
                 domain);
  st.counters.grain_steps = part.grain_steps;
  st.counters.awake_grain_steps = part.awake_grain_steps;
  sim.set_projectile(st.projectile, Simulation::ProjectileContacts::kInState);
  sim.resume_at_rebuild(part.contacts, st.counters, checkpoint.ranks == comm.size());
  return observe_impact(plan, sim, st, true, listener, checkpoints, t0, cpu0);
}

}  // namespace crater
