// crater-bench: speed of the engine on a fixed settled bed, on one core.
//   crater-bench [--spec SCENE.json] [--steps N] [--bed BED.h5] [--repeat K]
// Runs the bed for N steps as in the settling phase (settling friction, no projectile) and as
// in the impact phase (projectile striking at V_p), alternating K times so that both phases see
// the same machine load, and prints particle-steps per second per core for each, their ratio,
// and the peak memory per grain. Without --bed the bed is prepared first (and saved next to
// the working directory as bench-bed-<hash>.h5 for the next run).
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "crater/bed_preparation.hpp"
#include "crater/impact_run.hpp"
#include "crater/io/bed_file.hpp"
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

crater::PreparedBed bench_bed(const Options& o, const crater::SceneConfig& scene) {
  const fs::path path = o.bed.empty() ? fs::path("bench-bed-" + crater::bed_spec_hash(scene) + ".h5")
                                      : fs::path(o.bed);
  if (fs::exists(path)) return crater::io::load_prepared_bed(path);
  std::printf("preparing the bed of %s (saved as %s)...\n", o.spec.c_str(), path.string().c_str());
  crater::PreparedBed bed = crater::prepare_bed(scene, nullptr);
  crater::io::save_prepared_bed(path, bed);
  return bed;
}

crater::Simulation make_simulation(const crater::SceneConfig& scene, const crater::PreparedBed& bed,
                                   bool impact) {
  const double v_p = crater::impact_speed_of(scene);
  const double dt = crater::choose_time_step(scene, v_p).time_step;
  crater::ContactModel model = crater::ContactModel::from_scene(scene);
  if (!impact) model.grain_grain.friction = scene.bed.settling_friction;
  crater::ContainerWalls walls{bed.bottom_height, 0.5 * scene.container.diameter, std::nullopt};
  crater::Simulation sim(bed.grains, walls, model, crater::simulation_settings(scene, dt));
  sim.resume(bed.contacts);
  if (impact) {
    auto p = crater::ProjectileState::make(scene.projectile.diameter, scene.projectile.material.density);
    double top = 0.0;
    for (std::size_t i = 0; i < bed.grains.size(); ++i) {
      top = std::max(top, bed.grains.position[i].y() + bed.grains.radius[i]);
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
                  std::int64_t steps, std::int64_t* rebuilds, std::size_t* engine_bytes) {
  crater::Simulation sim = make_simulation(scene, bed, impact);
  const auto t0 = std::chrono::steady_clock::now();
  sim.run(steps);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  *rebuilds = sim.list_rebuilds();
  *engine_bytes = std::max(*engine_bytes, sim.memory_bytes());
  return seconds;
}

double peak_rss_bytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) * 1024.0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Options o = parse(argc, argv);
    const crater::SceneConfig scene = crater::load_scene_file(o.spec);
    const crater::PreparedBed bed = bench_bed(o, scene);
    const double n = static_cast<double>(bed.grains.size());
    std::printf("bed: %zu grains, phi = %.4f, %zu active contacts; %lld steps per phase, %d rounds\n",
                bed.grains.size(), bed.packing_fraction, bed.contacts.size(),
                static_cast<long long>(o.steps), o.repeat);
    std::vector<double> settle, impact;
    std::int64_t settle_rebuilds = 0, impact_rebuilds = 0;
    std::size_t engine_bytes = 0;
    for (int round = 0; round < o.repeat; ++round) {
      settle.push_back(time_phase(scene, bed, false, o.steps, &settle_rebuilds, &engine_bytes));
      impact.push_back(time_phase(scene, bed, true, o.steps, &impact_rebuilds, &engine_bytes));
    }
    // The fastest round is the least disturbed by other work on a shared machine.
    const double best_settle = *std::min_element(settle.begin(), settle.end());
    const double best_impact = *std::min_element(impact.begin(), impact.end());
    const double work = n * static_cast<double>(o.steps);
    std::printf("settling phase: %8.3f s  %6.3g particle-steps/s/core  (%lld list builds)\n",
                best_settle, work / best_settle, static_cast<long long>(settle_rebuilds));
    std::printf("impact phase:   %8.3f s  %6.3g particle-steps/s/core  (%lld list builds)\n",
                best_impact, work / best_impact, static_cast<long long>(impact_rebuilds));
    std::printf("impact / settling speed: %.3f\n", best_settle / best_impact);
    std::printf("memory: engine state %.0f bytes per grain; process peak %.1f MiB = %.0f bytes per "
                "grain (includes the loaded bed and a second copy of the state)\n",
                static_cast<double>(engine_bytes) / n, peak_rss_bytes() / (1024.0 * 1024.0),
                peak_rss_bytes() / n);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "crater-bench: %s\n", e.what());
    return 1;
  }
}
