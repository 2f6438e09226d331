#include "crater/impact_run.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "crater/bed_preparation.hpp"
#include "crater/diagnostics/granular_temperature.hpp"
#include "crater/diagnostics/height_map.hpp"
#include "crater/diagnostics/projectile_probe.hpp"
#include "crater/parallel/bed_distribution.hpp"
#include "crater/simulation.hpp"
#include "crater/stop_signal.hpp"
#include "crater/time_step.hpp"

namespace crater {

namespace {

using Clock = std::chrono::steady_clock;

// Overlaps beyond this fraction of a radius make the Hertz law (small strain) questionable.
constexpr double kSoftGrainOverlap = 0.1;
// Steps between polls for a stop signal (each poll is a reduction over the ranks).
constexpr std::int64_t kStopPollSteps = 100;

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

struct StopCheck {
  double rest_speed, rest_duration, bed_energy_limit, max_time;
  double below_since = -1.0;

  // Returns a reason to stop, or an empty string.
  std::string operator()(const Simulation& sim, double t) {
    if (t >= max_time) return "time limit (stop.max_time)";
    if (sim.projectile().velocity.norm() >= rest_speed) {
      below_since = -1.0;
      return "";
    }
    if (below_since < 0.0) below_since = t;
    if (t - below_since < rest_duration) return "";
    if (sim.grain_kinetic_energy() > bed_energy_limit) return "";
    return "projectile at rest and bed calm";
  }
};

// A progress report and the projectile samples gathered since the last one.
void report(const Simulation& sim, const ImpactListener& listener, const ProjectileProbe& probe,
            std::size_t& reported_samples, Clock::time_point t0, double max_time, double radius) {
  if (listener.kinematics) {
    listener.kinematics(probe.samples(), reported_samples);
    reported_samples = probe.samples().time.size();
  }
  if (!listener.progress) return;
  std::ostringstream m;
  m << "depth " << -(sim.projectile().position.y() - radius) << " m, V_y "
    << sim.projectile().velocity.y() << " m/s";
  const Communicator& comm = sim.comm();
  if (comm.size() > 1) {
    // Collective: every rank reaches this report at the same step.
    const auto owned = static_cast<double>(sim.grains().owned());
    double grains[2] = {owned, owned};
    comm.max(&grains[0], 1);
    comm.sum(&grains[1], 1);
    m << ", " << comm.size() << " ranks, grains per rank max " << grains[0] << " / mean "
      << grains[1] / comm.size();
  }
  listener.progress({"impact", sim.step_count(), sim.time(),
                     std::chrono::duration<double>(Clock::now() - t0).count(),
                     sim.time() / max_time, m.str()});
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

bool same_law(const ContactSubModels& a, const ContactSubModels& b) {
  return a.rolling == b.rolling && a.tangential == b.tangential &&
         a.rolling_stiffness_factor == b.rolling_stiffness_factor &&
         a.rolling_viscous_damping == b.rolling_viscous_damping;
}

// The angle spring keeps an angle in a contact's rolling history, the EPSD forms a torque.
bool rolling_history_is_angle(RollingModel m) { return m == RollingModel::kAngleSpring; }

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

ModelRecord model_record(const SceneConfig& scene, const TimeStepChoice& dt) {
  ModelRecord m;
  m.stiffness_scale = scene.model.stiffness_scale;
  m.grain_youngs_modulus = scene.grain_material.youngs_modulus;
  m.projectile_youngs_modulus = scene.projectile.material.youngs_modulus;
  m.rayleigh_fraction = dt.time_step / dt.rayleigh_time;
  m.quiescence = scene.model.quiescence.enabled;
  m.auto_sized = scene.model.auto_size.enabled;
  m.recommended_container_diameter = scene.model.recommended_container_diameter;
  m.recommended_bed_depth = scene.model.recommended_bed_depth;
  m.chosen_model = scene.model.chosen_model;
  m.rolling_model = std::string(rolling_model_name(scene.contact_law.rolling));
  m.tangential_model = std::string(tangential_model_name(scene.contact_law.tangential));
  return m;
}

}  // namespace

RunResult run_impact(const SceneConfig& scene, const PreparedBed& bed_in,
                     const ImpactListener& listener, const Communicator& comm) {
  const auto t0 = Clock::now();
  const double v_p = impact_speed_of(scene);
  const TimeStepChoice dt = choose_time_step(scene, v_p);
  const bool relax_first = moduli_differ(bed_in, scene) || !same_law(bed_in.contact_law, scene.contact_law);
  const PreparedBed bed =
      relax_first ? relaxed_with(scene, with_rolling_histories_released(bed_in, scene), dt.time_step, comm)
                  : bed_in;
  const double cpu0 = process_cpu_seconds();
  ContainerWalls walls{bed.bottom_height, 0.5 * scene.container.diameter, std::nullopt};
  SimulationSettings settings = simulation_settings(scene, dt.time_step);
  if (scene.model.quiescence.enabled) {
    settings.quiescence = {true, scene.model.quiescence.speed_fraction * v_p,
                           static_cast<std::int32_t>(scene.model.quiescence.quiet_steps),
                           scene.model.quiescence.force_fraction};
  }
  Simulation sim(bed.grains, walls, ContactModel::from_scene(scene), settings, comm,
                 scene_decomposition(scene, comm));
  sim.resume(bed.contacts);

  ProjectileState p = ProjectileState::make(scene.projectile.diameter, scene.projectile.material.density);
  const double cx = scene.projectile.impact_x, cz = scene.projectile.impact_z;
  p.position = Vec3(cx, touch_height(bed.grains, p.radius, cx, cz, comm), cz);
  p.velocity = Vec3(0.0, -v_p, 0.0);
  p.angular_velocity = scene.projectile.spin;
  sim.set_projectile(p);

  RunResult result;
  result.engine_version = CRATER_VERSION;
  result.spec_json = scene.spec_json;
  result.warnings = dt.warnings;
  result.warnings.insert(result.warnings.end(), scene.model.warnings.begin(), scene.model.warnings.end());
  result.model = model_record(scene, dt);
  result.model.bed_relaxed_to_model = relax_first;
  result.packing_fraction = bed.packing_fraction;
  result.bed_height = -bed.bottom_height;
  result.container_diameter = scene.container.diameter;
  result.projectile_diameter = scene.projectile.diameter;
  result.projectile_mass = p.mass;

  const GrainStatistics sizes = sim.grain_statistics();
  const double d_mean = sizes.d_mean;
  const double radius = 0.5 * scene.container.diameter;
  const double map_cell = scene.outputs.height_map_cell_size > 0 ? scene.outputs.height_map_cell_size : 2.0 * d_mean;
  const double field_cell = scene.outputs.field_cell_size > 0 ? scene.outputs.field_cell_size : 3.0 * d_mean;
  const double map_radius = radius - sizes.d_max;
  result.height_maps.grid = column_grid(radius, map_cell);
  result.height_maps.initial = surface_height_map(sim.grains(), result.height_maps.grid, map_radius, comm);
  result.temperature.grid = temperature_grid(scene, bed, field_cell);
  result.snapshots.push_back(gather_snapshot(comm, sim.grains(), 0, 0.0));

  ProjectileProbe probe(scene.outputs.kinematics_interval, sim.settings().gravity);
  const double k_v = 0.5 * p.mass * v_p * v_p;
  StopCheck stop{scene.stop.rest_speed > 0 ? scene.stop.rest_speed : 0.01 * v_p,
                 scene.stop.rest_duration, scene.stop.bed_energy_ratio * k_v, scene.stop.max_time};
  double next_field = 0.0, next_progress = scene.outputs.progress_interval;
  std::string reason;
  std::size_t reported_samples = 0;
  while (reason.empty()) {
    const double t = sim.time();
    if (t + 1e-12 >= next_field) {
      const TemperatureFrame f = granular_temperature_slice(
          sim.grains(), result.temperature.grid, sim.projectile().position.z(), comm);
      result.temperature.step.push_back(sim.step_count());
      result.temperature.time.push_back(t);
      result.temperature.theta.push_back(f.theta);
      result.temperature.grain_count.push_back(f.grain_count);
      next_field += scene.outputs.field_interval;
      result.temperature.plane_z = sim.projectile().position.z();
      if (listener.temperature) listener.temperature(result.temperature, result.temperature.time.size() - 1);
    }
    sim.step();
    if (sim.step_count() % kStopPollSteps == 0) throw_if_stop_requested(comm, "impact");
    if (sim.projectile().position.y() - p.radius < bed.bottom_height) {
      throw std::runtime_error("the projectile reached the container bottom: the bed (" +
                               std::to_string(-bed.bottom_height) +
                               " m) is too shallow for this impact; raise the grain counts");
    }
    probe.observe(sim.projectile(), sim.time(), sim.step_count());
    if (sim.time() >= next_progress) {
      report(sim, listener, probe, reported_samples, t0, scene.stop.max_time, p.radius);
      next_progress += scene.outputs.progress_interval;
    }
    reason = stop(sim, sim.time());
  }
  result.temperature.plane_z = sim.projectile().position.z();
  result.height_maps.final = surface_height_map(sim.grains(), result.height_maps.grid, map_radius, comm);
  result.snapshots.push_back(gather_snapshot(comm, sim.grains(), sim.step_count(), sim.time()));
  result.kinematics = probe.samples();
  if (listener.kinematics) listener.kinematics(result.kinematics, reported_samples);
  result.observables = projectile_observables(probe, v_p, scene.numerics.gravity, scene.outputs.acceleration_window);
  result.observables.came_to_rest = reason != "time limit (stop.max_time)";
  result.crater_profile = azimuthal_profile(result.height_maps, sim.projectile().position.x(),
                                            sim.projectile().position.z(), map_radius);
  crater_diameters(result.crater_profile, map_radius, result.observables);

  RunStatistics& st = result.statistics;
  st.grains = sizes.count;
  st.steps = sim.step_count();
  st.time_step = sim.time_step();
  st.simulated_time = sim.time();
  st.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  st.particle_steps_per_second = static_cast<double>(st.grains) * static_cast<double>(st.steps) / st.wall_seconds;
  st.neighbor_rebuilds = sim.list_rebuilds();
  st.stop_reason = reason;
  st.max_overlap_ratio = sim.largest_overlap_ratio();
  st.cpu_seconds = comm.sum(process_cpu_seconds() - cpu0);
  result.model.awake_fraction = sim.awake_fraction();
  st.ranks = comm.size();
  const double work = sim.step_times().forces + sim.step_times().lists;
  double balance[4] = {static_cast<double>(sim.grains().owned()), work,
                       static_cast<double>(sim.grains().owned()), work};
  comm.max(balance, 2);
  comm.sum(balance + 2, 2);
  st.grain_imbalance = balance[0] / (balance[2] / comm.size());
  st.compute_imbalance = balance[3] > 0.0 ? balance[1] / (balance[3] / comm.size()) : 1.0;
  if (st.max_overlap_ratio > kSoftGrainOverlap) {
    std::ostringstream w;
    w << "the largest contact overlap reached " << 100.0 * st.max_overlap_ratio
      << " % of a grain radius: Hertz contacts assume small overlaps, so the grains are too soft "
         "for this impact speed (raise materials.grain.youngs_modulus or lower the speed)";
    result.warnings.push_back(w.str());
  }
  return result;
}

}  // namespace crater
