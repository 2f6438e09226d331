// crater-bench: speed of the engine on a fixed settled bed.
//   [mpirun -n K] crater-bench [--spec SCENE.json] [--steps N] [--bed BED.h5] [--repeat R]
// Runs the bed for N steps as in the settling phase (settling friction, no projectile) and as
// in the impact phase (projectile striking at V_p), alternating K times so that both phases see
// the same machine load, and prints particle-steps per second per core for each, their ratio,
// and the peak memory per grain. Without --bed the bed is prepared first (and saved next to
// the working directory as bench-bed-<hash>.h5 for the next run). Under mpirun the bed is split
// over the ranks as in a run; the figures are then per core, with the ranks' grain counts.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "crater/bed_preparation.hpp"
#include "crater/diagnostics/run_accounting.hpp"
#include "crater/impact_run.hpp"
#include "crater/io/bed_file.hpp"
#include "crater/parallel/bed_distribution.hpp"
#include "crater/parallel/mpi_communicator.hpp"
#include "crater/simulation.hpp"
#include "crater/spec/spec_adapter.hpp"
#include "crater/time_step.hpp"

namespace fs = std::filesystem;

namespace {

struct Options {
  std::string spec = "deploy/scenes/small.json";
  std::int64_t steps = 2000;
  int repeat = 3;
  std::string bed;
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--spec") o.spec = value;
    else if (flag == "--steps") o.steps = std::stoll(value);
    else if (flag == "--repeat") o.repeat = std::stoi(value);
    else if (flag == "--bed") o.bed = value;
    else throw std::invalid_argument("unknown option " + flag);
  }
  return o;
}

// The whole bed, on every rank.
crater::PreparedBed bench_bed(const Options& o, const crater::SceneConfig& scene,
                              const crater::Communicator& comm) {
  const fs::path path = o.bed.empty() ? fs::path("bench-bed-" + crater::bed_spec_hash(scene) + ".h5")
                                      : fs::path(o.bed);
  if (!fs::exists(path)) {
    if (comm.is_root()) {
      std::printf("preparing the bed of %s (saved as %s)...\n", o.spec.c_str(), path.string().c_str());
    }
    const crater::PreparedBed whole =
        crater::gather_bed(comm, crater::prepare_bed(scene, nullptr, nullptr, comm));
    if (comm.is_root()) crater::io::save_prepared_bed(path, whole);
    double done = 1.0;
    comm.sum(&done, 1);  // everyone waits for the file
  }
  return crater::io::load_prepared_bed(path);
}

crater::Simulation make_simulation(const crater::SceneConfig& scene, const crater::PreparedBed& whole,
                                   bool impact, const crater::Communicator& comm) {
  const crater::DomainDecomposition domain = crater::scene_decomposition(scene, comm);
  const crater::PreparedBed bed = crater::select_owned(whole, domain);
  const double v_p = crater::impact_speed_of(scene);
  const double dt = crater::choose_time_step(scene, v_p).time_step;
  crater::ContactModel model = crater::ContactModel::from_scene(scene);
  if (!impact) model.grain_grain.friction = scene.bed.settling_friction;
  crater::ContainerWalls walls{bed.bottom_height, 0.5 * scene.container.diameter, std::nullopt};
  crater::Simulation sim(bed.grains, walls, model, crater::simulation_settings(scene, dt), comm, domain);
  sim.resume(bed.contacts);
  if (impact) {
    auto p = crater::ProjectileState::make(scene.projectile.diameter, scene.projectile.material.density);
    double top = 0.0;
    for (std::size_t i = 0; i < whole.grains.size(); ++i) {
      top = std::max(top, whole.grains.position[i].y() + whole.grains.radius[i]);
    }
    p.position = crater::Vec3(0.0, top + p.radius, 0.0);
    p.velocity = crater::Vec3(0.0, -v_p, 0.0);
    p.angular_velocity = scene.projectile.spin;
    sim.set_projectile(p);
  }
  sim.step();  // set-up (lists, first forces) is not part of the timed loop
  return sim;
}

// Seconds for `steps` steps of a fresh simulation of the phase.
double time_phase(const crater::SceneConfig& scene, const crater::PreparedBed& bed, bool impact,
                  std::int64_t steps, std::int64_t* rebuilds, std::size_t* engine_bytes,
                  const crater::Communicator& comm, std::size_t* owned, crater::StepTimes* times) {
  crater::Simulation sim = make_simulation(scene, bed, impact, comm);
  const auto t0 = std::chrono::steady_clock::now();
  sim.run(steps);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  *rebuilds = sim.list_rebuilds();
  *engine_bytes = std::max(*engine_bytes, engine_memory_bytes(sim));
  *owned = sim.grains().owned();
  *times = sim.step_times();
  return comm.max(seconds);
}

// Microseconds per step in each phase, as "name mean [max]" over the ranks.
std::string phase_split(const crater::StepTimes& t, std::int64_t steps, const crater::Communicator& comm) {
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

}  // namespace

int main(int argc, char** argv) {
  crater::MpiSession mpi(&argc, &argv);
  const crater::MpiCommunicator comm;
  const bool root = comm.is_root();
  try {
    const Options o = parse(argc, argv);
    const crater::SceneConfig scene = crater::load_scene_file(o.spec);
    const crater::PreparedBed bed = bench_bed(o, scene, comm);
    const double n = static_cast<double>(bed.grains.size());
    const double cores = comm.size();
    if (root) {
      std::printf("bed: %zu grains, phi = %.4f, %zu active contacts; %lld steps per phase, %d rounds, "
                  "%d rank(s)\n",
                  bed.grains.size(), bed.packing_fraction, bed.contacts.size(),
                  static_cast<long long>(o.steps), o.repeat, comm.size());
    }
    std::vector<double> settle, impact;
    std::int64_t settle_rebuilds = 0, impact_rebuilds = 0;
    std::size_t engine_bytes = 0, owned = 0;
    crater::StepTimes settle_times, impact_times;
    for (int round = 0; round < o.repeat; ++round) {
      settle.push_back(time_phase(scene, bed, false, o.steps, &settle_rebuilds, &engine_bytes, comm,
                                  &owned, &settle_times));
      impact.push_back(time_phase(scene, bed, true, o.steps, &impact_rebuilds, &engine_bytes, comm,
                                  &owned, &impact_times));
    }
    const std::string settle_split = phase_split(settle_times, o.steps, comm);
    const std::string impact_split = phase_split(impact_times, o.steps, comm);
    // Load balance: the ranks' grain counts (largest over mean).
    double counts[2] = {static_cast<double>(owned), static_cast<double>(owned)};
    comm.max(&counts[0], 1);
    comm.sum(&counts[1], 1);
    const double imbalance = counts[0] / (counts[1] / cores);
    if (!root) return 0;
    // The fastest round is the least disturbed by other work on a shared machine.
    const double best_settle = *std::min_element(settle.begin(), settle.end());
    const double best_impact = *std::min_element(impact.begin(), impact.end());
    const double work = n * static_cast<double>(o.steps);
    std::printf("settling phase: %8.3f s  %6.3g particle-steps/s/core  (%lld list builds)\n",
                best_settle, work / best_settle / cores, static_cast<long long>(settle_rebuilds));
    std::printf("impact phase:   %8.3f s  %6.3g particle-steps/s/core  (%lld list builds)\n",
                best_impact, work / best_impact / cores, static_cast<long long>(impact_rebuilds));
    std::printf("ranks: %d, grains per rank: largest %.0f, mean %.0f (imbalance %.3f)\n", comm.size(),
                counts[0], counts[1] / cores, imbalance);
    std::printf("impact / settling speed: %.3f\n", best_settle / best_impact);
    std::printf("per step, last round (mean over ranks, max in brackets), settling: %s\n",
                settle_split.c_str());
    std::printf("per step, last round (mean over ranks, max in brackets), impact:   %s\n",
                impact_split.c_str());
    std::printf("memory: engine state %.0f bytes per grain; process peak %.1f MiB = %.0f bytes per "
                "grain (includes the loaded bed and a second copy of the state)\n",
                static_cast<double>(engine_bytes) / n, peak_rss_bytes() / (1024.0 * 1024.0),
                peak_rss_bytes() / n);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "crater-bench: %s\n", e.what());
    if (comm.size() > 1) MPI_Abort(MPI_COMM_WORLD, 1);
    return 1;
  }
}
