// crater-solve: runs one impact scene.
//   crater-solve --spec SCENE.json --out DIR [--bed BED.h5] [--bed-cache DIR]
// Prepares the bed (or loads a saved one), runs the impact, and writes DIR/result.h5 (H5MD),
// DIR/result.xmf (ParaView) and DIR/summary.json. A bed it prepares is saved as DIR/bed.h5,
// or as <bed-cache>/<bed hash>.h5 so that impacts sharing a bed spec reuse it.
// Exit codes: 0 done, 2 bad arguments or spec, 3 numerical instability, 1 other failure.
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>

#include "crater/bed_preparation.hpp"
#include "crater/impact_run.hpp"
#include "crater/io/atomic_output.hpp"
#include "crater/io/bed_file.hpp"
#include "crater/io/h5md_writer.hpp"
#include "crater/scene_validation.hpp"
#include "crater/simulation.hpp"
#include "crater/spec/spec_adapter.hpp"
#include "crater/spec/summary_json.hpp"
#include "crater/time_step.hpp"

namespace fs = std::filesystem;

namespace {

struct Arguments {
  std::string spec;
  fs::path out;
  std::optional<fs::path> bed;
  std::optional<fs::path> bed_cache;
};

constexpr const char* kUsage =
    "usage: crater-solve --spec SCENE.json --out DIR [--bed BED.h5] [--bed-cache DIR]\n";

std::optional<Arguments> parse_arguments(int argc, char** argv) {
  Arguments a;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--help" || flag == "-h") return std::nullopt;
    if (i + 1 >= argc) throw std::invalid_argument(flag + " needs a value");
    const std::string value = argv[++i];
    if (flag == "--spec") {
      a.spec = value;
    } else if (flag == "--out") {
      a.out = value;
    } else if (flag == "--bed") {
      a.bed = value;
    } else if (flag == "--bed-cache") {
      a.bed_cache = value;
    } else {
      throw std::invalid_argument("unknown option " + flag);
    }
  }
  if (a.spec.empty() || a.out.empty()) throw std::invalid_argument("--spec and --out are required");
  return a;
}

void print_progress(const crater::Progress& p) {
  std::printf("[%-6s] step %9lld  t = %8.5f s  wall %7.1f s", p.phase.c_str(),
              static_cast<long long>(p.step), p.simulated_time, p.wall_seconds);
  if (p.fraction_done >= 0.0) std::printf("  %5.1f %%", 100.0 * p.fraction_done);
  std::printf("  %s\n", p.message.c_str());
  std::fflush(stdout);
}

crater::PreparedBed obtain_bed(const Arguments& args, const crater::SceneConfig& scene) {
  if (args.bed) {
    std::printf("loading bed %s\n", args.bed->string().c_str());
    return crater::io::load_prepared_bed(*args.bed);
  }
  const fs::path cached = args.bed_cache ? *args.bed_cache / (crater::bed_spec_hash(scene) + ".h5")
                                         : args.out / "bed.h5";
  if (args.bed_cache && fs::exists(cached)) {
    std::printf("reusing prepared bed %s\n", cached.string().c_str());
    return crater::io::load_prepared_bed(cached);
  }
  crater::BedPreparationReport report;
  crater::PreparedBed bed = crater::prepare_bed(scene, print_progress, &report);
  bed.bed_spec_json = crater::bed_spec_key(scene);
  std::printf("bed prepared: %zu grains (%lld inserted, %lld trimmed), phi = %.4f, height %.4f m, "
              "%.1f s wall\n",
              bed.grains.size(), static_cast<long long>(bed.inserted_grains),
              static_cast<long long>(report.trimmed_grains), bed.packing_fraction,
              -bed.bottom_height, report.wall_seconds);
  for (const auto& w : report.warnings) std::printf("warning: %s\n", w.c_str());
  fs::create_directories(cached.parent_path());
  crater::io::save_prepared_bed(cached, bed);
  return bed;
}

void write_summary(const fs::path& path, const crater::RunResult& result) {
  crater::io::AtomicOutput out(path);
  {
    std::ofstream file(out.temporary_path());
    file << crater::summary_json(result);
    if (!file) throw std::runtime_error("cannot write " + out.temporary_path().string());
  }
  out.commit();
}

int run(const Arguments& args) {
  const crater::SceneConfig scene = crater::load_scene_file(args.spec);
  fs::create_directories(args.out);
  const auto wall_start = std::chrono::steady_clock::now();
  crater::PreparedBed bed = obtain_bed(args, scene);
  const double preparation_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  crater::RunResult result = crater::run_impact(scene, bed, print_progress);
  result.statistics.preparation_wall_seconds = args.bed ? 0.0 : preparation_seconds;
  crater::io::write_result_h5md(args.out / "result.h5", result);
  write_summary(args.out / "summary.json", result);

  const auto& o = result.observables;
  std::printf("impact done (%s): delta = %.5f m, D_c = %.5f m, D_0 = %.5f m, t_c = %.5f s, "
              "rebound = %.6f m, a_y,peak = %.2f g\n",
              result.statistics.stop_reason.c_str(), o.penetration_depth, o.crater_diameter,
              o.crater_diameter_zero, o.stopping_time, o.rebound, o.peak_acceleration_g);
  std::printf("%lld grains x %lld steps in %.2f s: %.3g particle-steps/s\n",
              static_cast<long long>(result.statistics.grains),
              static_cast<long long>(result.statistics.steps), result.statistics.wall_seconds,
              result.statistics.particle_steps_per_second);
  for (const auto& w : result.warnings) std::printf("warning: %s\n", w.c_str());
  std::printf("results in %s\n", args.out.string().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::optional<Arguments> args;
  try {
    args = parse_arguments(argc, argv);
    if (!args) {
      std::fputs(kUsage, stdout);
      return 0;
    }
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "crater-solve: %s\n%s", e.what(), kUsage);
    return 2;
  }
  try {
    return run(*args);
  } catch (const crater::SpecError& e) {
    std::fprintf(stderr, "crater-solve: invalid spec: %s\n", e.what());
    return 2;
  } catch (const crater::UnstableTimeStep& e) {
    std::fprintf(stderr, "crater-solve: invalid spec: %s\n", e.what());
    return 2;
  } catch (const crater::NumericalInstability& e) {
    std::fprintf(stderr, "crater-solve: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "crater-solve: %s\n", e.what());
    return 1;
  }
}
