// crater-bench: speed of the engine on a fixed settled bed.
//   [mpirun -n K] crater-bench [--spec SCENE.json] [--steps N] [--bed BED.h5] [--repeat R]
//                              [--phase both|settle|impact] [--rebalance EVERY]
//                              [--order rows|morton]
// Runs the bed for N steps as in the settling phase (settling friction, no projectile) and as
// in the impact phase (projectile striking at V_p above the spec's impact point), alternating R
// times so that both phases see the same machine load, and prints particle-steps per second per
// core for each, their ratio, the time step, the engine's memory per grain at the impact and the
// ranks' balance (max/mean of per-rank contact evaluations and force seconds). The impact's
// column cuts are rebalanced as in a run (every kImpactRebalanceEvery list builds); --rebalance
// sets the interval, 0 keeps them fixed. Without --bed the bed is prepared first (and saved next to
// the working directory as bench-bed-<hash>.h5 for the next run). Under mpirun the bed is split
// over the ranks as in a run; the figures are then per core, with the ranks' grain counts.
#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "command_line.hpp"
#include "crater/admission/time_step.hpp"
#include "crater/bed_preparation.hpp"
#include "crater/impact_run.hpp"
#include "crater/io/bed_file.hpp"
#include "crater/mpi/mpi_communicator.hpp"
#include "crater/parallel/bed_distribution.hpp"
#include "crater/run_plan.hpp"
#include "crater/simulation/run_accounting.hpp"
#include "crater/simulation/simulation.hpp"
#include "crater/spec/spec_adapter.hpp"

namespace fs = std::filesystem;

namespace {

struct Options {
  std::string spec = "deploy/scenes/small.json";
  std::int64_t steps = 2000;
  int repeat = 3;
  std::string bed;
  bool settle = true, impact = true;  // --phase
  int rebalance = crater::kImpactRebalanceEvery;
  crater::SpatialOrder order = crater::SimulationSettings{}.spatial_order;
  double hot_skin = 0.0;  // --hot-skin (0: the scene's)
};

constexpr const char* kHelp =
    "Speed of the engine on a fixed settled bed: particle-steps per second per core in the\n"
    "settling and the impact phase, their ratio, memory per grain and the ranks' balance.\n"
    "  --spec SCENE.json    the scene (default deploy/scenes/small.json)\n"
    "  --steps N            steps per phase and round (default 2000)\n"
    "  --repeat R           rounds, alternating the phases (default 3)\n"
    "  --bed BED.h5         the bed (default: prepared and saved as bench-bed-<hash>.h5)\n"
    "  --phase P            both, settle or impact (default both)\n"
    "  --rebalance EVERY    the impact's cut rebalancing interval in list builds (0: fixed)\n"
    "  --order rows|morton  the grains' storage order (spatial_order.hpp; default the engine's)\n"
    "  --hot-skin F         the impact's hot-skin factor (neighbor/hot_grains.hpp; 1: off;\n"
    "                       default the scene's)\n"
    "  --help, -h           this text;  --version  the version\n"
    "exit codes: 0 done, 1 failure (a bad spec, a missing file), 2 bad arguments\n";

// Returns the exit code when there is nothing to run (help, version, a usage mistake).
std::optional<int> parse(int argc, char** argv, Options* o) {
  crater::apps::CommandLine cli(
      "crater-bench",
      "[--spec SCENE.json] [--steps N] [--bed BED.h5] [--repeat R] "
      "[--phase both|settle|impact] [--rebalance EVERY] [--order rows|morton] [--hot-skin F]",
      kHelp);
  std::string steps, repeat, phase, rebalance, order, hot_skin;
  cli.value("--spec", &o->spec);
  cli.value("--steps", &steps);
  cli.value("--repeat", &repeat);
  cli.value("--bed", &o->bed);
  cli.value("--phase", &phase);
  cli.value("--rebalance", &rebalance);
  cli.value("--order", &order);
  cli.value("--hot-skin", &hot_skin);
  cli.set_quiet(!crater::apps::first_rank_of_launch());
  if (const auto code = cli.parse(argc, argv)) return code;
  try {
    if (!steps.empty()) o->steps = crater::apps::integer_option("--steps", steps, 1);
    if (!repeat.empty())
      o->repeat = static_cast<int>(crater::apps::integer_option("--repeat", repeat, 1));
    if (!rebalance.empty())
      o->rebalance = static_cast<int>(crater::apps::integer_option("--rebalance", rebalance, 0));
    if (!hot_skin.empty()) {
      char* end = nullptr;
      o->hot_skin = std::strtod(hot_skin.c_str(), &end);
      if (end == hot_skin.c_str() || *end != '\0' || !(o->hot_skin >= 1.0))
        throw crater::apps::UsageError("--hot-skin takes a factor >= 1, got " + hot_skin);
    }
    if (order == "rows") o->order = crater::SpatialOrder::kCellRows;
    if (order == "morton") o->order = crater::SpatialOrder::kMorton;
    if (!order.empty() && order != "rows" && order != "morton")
      throw crater::apps::UsageError("--order takes rows or morton, got " + order);
    if (!phase.empty() && phase != "both" && phase != "settle" && phase != "impact")
      throw crater::apps::UsageError("--phase takes both, settle or impact, got " + phase);
  } catch (const crater::apps::UsageError& e) {
    return cli.usage_error(e.what());
  }
  o->settle = phase != "impact";
  o->impact = phase != "settle";
  return std::nullopt;
}

// The whole bed, on every rank.
crater::PreparedBed bench_bed(const Options& o, const crater::SceneConfig& scene,
                              const crater::Communicator& comm) {
  const fs::path path = o.bed.empty()
                            ? fs::path("bench-bed-" + crater::bed_spec_hash(scene) + ".h5")
                            : fs::path(o.bed);
  if (!fs::exists(path)) {
    if (comm.is_root()) {
      std::printf("preparing the bed of %s (saved as %s)...\n", o.spec.c_str(),
                  path.string().c_str());
    }
    const crater::PreparedBed whole =
        crater::gather_bed(comm, crater::prepare_bed(scene, nullptr, nullptr, comm));
    if (comm.is_root()) crater::io::save_prepared_bed(path, whole);
    double done = 1.0;
    comm.sum(&done, 1);  // everyone waits for the file
  }
  return crater::io::load_prepared_bed(path);
}

// rebalance: the impact's interval of cut moves (0: fixed); the settling phase keeps them fixed.
crater::Simulation make_simulation(const crater::SceneConfig& scene,
                                   const crater::PreparedBed& whole, bool impact, int rebalance,
                                   crater::SpatialOrder order, double hot_skin,
                                   const crater::Communicator& comm) {
  crater::DomainDecomposition domain = crater::scene_decomposition(scene, comm);
  if (impact) domain.with_rebalancing(rebalance);
  const crater::PreparedBed bed = crater::select_owned(whole, domain);
  const double v_p = crater::impact_speed_of(scene);
  const double dt = crater::choose_time_step(scene, v_p).time_step;
  crater::ContactModel model = crater::ContactModel::from_scene(scene);
  if (!impact) model.grain_grain.friction = scene.bed.settling_friction;
  crater::ContainerWalls walls{bed.bottom_height, 0.5 * scene.container.diameter, std::nullopt};
  crater::SimulationSettings settings = crater::simulation_settings(scene, dt);
  settings.spatial_order = order;
  if (hot_skin > 0.0) settings.hot_skin_factor = hot_skin;
  crater::Simulation sim(bed.grains, walls, model, settings, comm, domain);
  sim.resume(bed.contacts);
  if (impact) {
    auto p =
        crater::ProjectileState::make(scene.projectile.diameter, scene.projectile.material.density);
    double top = 0.0;
    for (std::size_t i = 0; i < whole.grains.size(); ++i) {
      top = std::max(top, whole.grains.position[i].y() + whole.grains.radius[i]);
    }
    // Above the impact point, touching the highest grain's level (bed_to_lammps.py does the same).
    p.position = crater::Vec3(scene.projectile.impact_x, top + p.radius, scene.projectile.impact_z);
    p.velocity = crater::Vec3(0.0, -v_p, 0.0);
    p.angular_velocity = scene.projectile.spin;
    sim.set_projectile(p);
  }
  sim.step();  // set-up (lists, first forces) is not part of the timed loop
  return sim;
}

// What one timed phase measured on this rank.
struct PhaseRecord {
  std::int64_t rebuilds = 0;
  crater::EngineMemory memory;  // at the end of the round that allocated most
  std::size_t owned = 0;
  double contacts = 0.0;  // Σ over the steps of the contacts evaluated (pairs, walls, projectile)
  double projectile_speed = 0.0;  // its vertical velocity after the steps (m/s), for sanity
  double cpu_seconds = 0.0;       // this process's CPU time for the steps (sharing-proof, 1 rank)
  crater::StepTimes times;
};

double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// Seconds for `steps` steps of a fresh simulation of the phase (the slowest rank's).
double time_phase(const crater::SceneConfig& scene, const crater::PreparedBed& bed, bool impact,
                  const Options& o, const crater::Communicator& comm, PhaseRecord* record) {
  const std::int64_t steps = o.steps;
  crater::Simulation sim =
      make_simulation(scene, bed, impact, o.rebalance, o.order, o.hot_skin, comm);
  double contacts = 0.0;
  const double cpu0 = process_cpu_seconds();
  const auto t0 = std::chrono::steady_clock::now();
  for (std::int64_t s = 0; s < steps; ++s) {
    sim.step();
    contacts += static_cast<double>(sim.last_contacts().contacts);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu = process_cpu_seconds() - cpu0;
  // The least disturbed round's (like the wall time's best, below).
  if (record->cpu_seconds == 0.0 || cpu < record->cpu_seconds) record->cpu_seconds = cpu;
  record->rebuilds = sim.list_rebuilds();
  const crater::EngineMemory memory = crater::engine_memory(sim);
  if (memory.total().allocated >= record->memory.total().allocated) record->memory = memory;
  record->owned = sim.grains().owned();
  record->contacts = contacts;
  record->projectile_speed = sim.projectile().velocity.y();
  record->times = sim.step_times();
  return comm.max(seconds);
}

// Largest over mean of one number across the ranks (1 on one rank).
double max_over_mean(double value, const crater::Communicator& comm) {
  double v[2] = {value, value};
  comm.max(&v[0], 1);
  comm.sum(&v[1], 1);
  return v[1] > 0.0 ? v[0] / (v[1] / comm.size()) : 1.0;
}

// Microseconds per step in each phase, as "name mean [max]" over the ranks.
std::string phase_split(const crater::StepTimes& t, std::int64_t steps,
                        const crater::Communicator& comm) {
  double mean[5] = {t.integrate, t.lists, t.ghosts, t.forces, t.reductions};
  double max[5] = {t.integrate, t.lists, t.ghosts, t.forces, t.reductions};
  comm.sum(mean, 5);
  comm.max(max, 5);
  const char* names[5] = {"integrate", "lists", "ghosts", "forces", "reductions"};
  std::string out;
  char item[96];
  for (int k = 0; k < 5; ++k) {
    const double scale = 1e6 / static_cast<double>(steps);
    std::snprintf(item, sizeof item, "%s%s %.1f [%.1f] us", k ? ", " : "", names[k],
                  scale * mean[k] / comm.size(), scale * max[k]);
    out += item;
  }
  return out;
}

double peak_rss_bytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) * 1024.0;
}

// Every rank's engine memory summed, per grain of the whole bed: allocated, in use, then in use
// by part (grain arrays, ghost entries per grain, pair arrays, pairs per grain, bookkeeping,
// contact lists).
std::vector<double> memory_per_grain(const crater::EngineMemory& m,
                                     const crater::Communicator& comm) {
  std::vector<double> v = {static_cast<double>(m.total().allocated),
                           static_cast<double>(m.total().used),
                           static_cast<double>(m.grain_fields.used),
                           static_cast<double>(m.ghosts),
                           static_cast<double>(m.pair_arrays.used),
                           static_cast<double>(m.pairs),
                           static_cast<double>(m.list_bookkeeping.used),
                           static_cast<double>(m.contact_lists.used),
                           static_cast<double>(m.owned)};
  comm.sum(v.data(), v.size());
  const double grains = v.back();
  v.pop_back();
  for (double& x : v) x /= grains;
  return v;
}

// One phase's line: best seconds, speed, list builds, balance and the per-step split.
void report_phase(const char* name, const std::vector<double>& seconds, const PhaseRecord& r,
                  double work, std::int64_t steps, const crater::Communicator& comm) {
  const double contacts = max_over_mean(r.contacts, comm);
  const double forces = max_over_mean(r.times.forces, comm);
  const std::string split = phase_split(r.times, steps, comm);
  const std::vector<double> memory = memory_per_grain(r.memory, comm);
  double cpu = r.cpu_seconds;
  comm.sum(&cpu, 1);
  if (!comm.is_root()) return;
  // The fastest round is the least disturbed by other work on a shared machine.
  const double best = *std::min_element(seconds.begin(), seconds.end());
  std::printf("%s phase: %8.3f s  %6.3g particle-steps/s/core  (%lld list builds)\n", name, best,
              work / best / comm.size(), static_cast<long long>(r.rebuilds));
  // On a shared machine the CPU time is the steadier figure (with MPI it includes waiting).
  std::printf("%s cpu: %8.3f s summed over ranks  %6.3g particle-steps/cpu-s\n", name, cpu,
              work / cpu);
  std::printf("%s balance (max/mean over ranks): contact evaluations %.3f, force seconds %.3f\n",
              name, contacts, forces);
  std::printf("%s per step, last round (mean over ranks, max in brackets): %s\n", name,
              split.c_str());
  if (r.projectile_speed != 0.0) {
    std::printf("%s projectile: v_y = %.6g m/s after the steps\n", name, r.projectile_speed);
  }
  std::printf("%s memory: engine state %.0f bytes per grain allocated, %.0f in use\n", name,
              memory[0], memory[1]);
  std::printf(
      "%s memory in use by part (bytes per grain): grain arrays %.0f (%.0f B per entry, %.3f "
      "ghost entries per grain), pair arrays %.0f (%.2f pairs per grain), list bookkeeping %.0f, "
      "projectile and wall lists %.0f\n",
      name, memory[2], static_cast<double>(crater::Particles::entry_bytes()), memory[3], memory[4],
      memory[5], memory[6], memory[7]);
}

}  // namespace

int main(int argc, char** argv) {
  // The command line before MPI: --help and --version answer at once and start nothing.
  Options o;
  if (const auto code = parse(argc, argv, &o)) return *code;
  crater::MpiSession mpi(&argc, &argv);
  const crater::MpiCommunicator comm;
  const bool root = comm.is_root();
  try {
    const crater::RunPlan plan = crater::resolve(crater::load_scene_file(o.spec));
    const crater::SceneConfig& scene = plan.scene;  // the phases below are built from it
    const crater::PreparedBed bed = bench_bed(o, scene, comm);
    const double n = static_cast<double>(bed.grains.size());
    if (root) {
      const double v_p = crater::impact_speed_of(scene);
      std::printf(
          "bed: %zu grains, phi = %.4f, %zu active contacts; %lld steps per phase, %d rounds, "
          "%d rank(s)\n",
          bed.grains.size(), bed.packing_fraction, bed.contacts.size(),
          static_cast<long long>(o.steps), o.repeat, comm.size());
      std::printf("time step: %.10g s, impact speed %.6g m/s at (%.4g, %.4g) m\n",
                  crater::choose_time_step(scene, v_p).time_step, v_p, scene.projectile.impact_x,
                  scene.projectile.impact_z);
    }
    std::vector<double> settle, impact;
    PhaseRecord settle_record, impact_record;
    for (int round = 0; round < o.repeat; ++round) {
      if (o.settle) settle.push_back(time_phase(scene, bed, false, o, comm, &settle_record));
      if (o.impact) impact.push_back(time_phase(scene, bed, true, o, comm, &impact_record));
    }
    const PhaseRecord& any = o.impact ? impact_record : settle_record;
    // Load balance: the ranks' grain counts (largest over mean).
    const double imbalance = max_over_mean(static_cast<double>(any.owned), comm);
    double largest = static_cast<double>(any.owned);
    comm.max(&largest, 1);
    const double work = n * static_cast<double>(o.steps);
    if (o.settle) report_phase("settling", settle, settle_record, work, o.steps, comm);
    if (o.impact) report_phase("impact", impact, impact_record, work, o.steps, comm);
    if (!root) return 0;
    std::printf("ranks: %d, grains per rank: largest %.0f, mean %.0f (imbalance %.3f)\n",
                comm.size(), largest, n / comm.size(), imbalance);
    if (o.settle && o.impact) {
      std::printf("impact / settling speed: %.3f\n",
                  *std::min_element(settle.begin(), settle.end()) /
                      *std::min_element(impact.begin(), impact.end()));
    }
    std::printf(
        "memory: process peak %.1f MiB = %.0f bytes per grain (includes the loaded bed and "
        "a second copy of the state)\n",
        peak_rss_bytes() / (1024.0 * 1024.0), peak_rss_bytes() / n);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "crater-bench: %s\n", e.what());
    if (comm.size() > 1) MPI_Abort(MPI_COMM_WORLD, 1);
    return 1;
  }
}
