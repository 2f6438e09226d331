// crater-stability-map: where each time step fails, as a CSV (docs/stability.md).
//   crater-stability-map [--out FILE.csv] [--diameter D] [--quick]
// Sweeps the time step (as a fraction of the Rayleigh time T_R of the grain) against the grains'
// Young's modulus and the impact speed, runs the three probes of crater/analysis/stability_probe
// at every point through the production engine, and writes one row per point with the class
// (stable, inaccurate, unstable, too_soft) and what choose_time_step says of the same step.
// Fractions of T_R and of the Hertz time do not depend on the grain size (both scale with r),
// so one diameter (default the paper's smallest, 0.6 mm) stands for all. --quick: a coarse grid.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "command_line.hpp"
#include "crater/admission/time_step.hpp"
#include "crater/analysis/stability_probe.hpp"

namespace {

struct Options {
  std::string out = "stability_map.csv";
  double diameter = 6e-4;
  bool quick = false;
};

// Returns the exit code when there is nothing to run (help, version, a usage mistake).
std::optional<int> parse(int argc, char** argv, Options* o) {
  crater::apps::CommandLine cli(
      "crater-stability-map", "[--out FILE.csv] [--diameter D] [--quick]",
      "Sweeps the time step against the grains' Young's modulus and the impact speed and\n"
      "writes where each step is stable, inaccurate or unstable (docs/stability.md).\n"
      "  --out FILE.csv   the map (default stability_map.csv)\n"
      "  --diameter D     the grain diameter in m (default 6e-4)\n"
      "  --quick          a coarse grid\n"
      "  --help, -h       this text;  --version  the version\n"
      "exit codes: 0 done, 1 failure, 2 bad arguments\n");
  std::string diameter;
  cli.value("--out", &o->out);
  cli.value("--diameter", &diameter);
  cli.flag("--quick", &o->quick);
  if (const auto code = cli.parse(argc, argv)) return code;
  try {
    if (!diameter.empty()) o->diameter = crater::apps::number_option("--diameter", diameter);
    if (!(o->diameter > 0.0)) throw crater::apps::UsageError("--diameter must be > 0 m");
  } catch (const crater::apps::UsageError& e) {
    return cli.usage_error(e.what());
  }
  return std::nullopt;
}

// n values from a to b, evenly spaced in log.
std::vector<double> log_spaced(double a, double b, int n) {
  std::vector<double> v;
  for (int k = 0; k < n; ++k) v.push_back(a * std::pow(b / a, k / (n - 1.0)));
  return v;
}

struct Grid {
  std::vector<double> youngs, speeds, fractions;
};

// Sand's E from 10⁶ to 10⁹ Pa (the paper's 10⁸, the demo scenes' 10⁷); speeds from a gentle
// touch to beyond a 1 m drop (√(2 g · 1 m) = 4.43 m/s); dt from 0.02 T_R to well past the
// validator's bound of one T_R, so that the unstable edge is on the map.
Grid sweep_grid(bool quick) {
  if (quick) return {{1e6, 1e7, 1e8, 1e9}, {0.1, 4.43}, log_spaced(0.02, 3.0, 7)};
  return {log_spaced(1e6, 1e9, 13), {0.1, 1.0, 4.43, 10.0}, log_spaced(0.02, 3.0, 25)};
}

// The part of the engine that stopped a probe, from its NumericalInstability message.
std::string stopped_by(const crater::StabilityReport& r) {
  for (const std::string* m : {&r.grains.failure, &r.projectile.failure, &r.pack.failure}) {
    if (m->empty()) continue;
    if (m->find("overlap") != std::string::npos) return "overlap";
    if (m->find("energy") != std::string::npos) return "energy";
    if (m->find("non-finite") != std::string::npos) return "non_finite";
    return "other";
  }
  return "none";
}

void write_header(std::ostream& out) {
  out << "E,v,dt,T_R,T_H,dt_over_TR,dt_over_TH,steps_per_collision,omega_dt,"
         "restitution_grains,restitution_projectile,restitution_error,energy_drift,"
         "pack_collisions_per_grain,peak_overlap_ratio,predicted_overlap_ratio,class,"
         "time_step_check,stopped_by\n";
}

// Restitutions of collisions that never ended are written as nan.
void write_row(std::ostream& out, const crater::StabilityPoint& p,
               const crater::StabilityReport& r) {
  auto restitution = [](const crater::CollisionMeasurement& m) {
    return m.separated ? m.restitution : NAN;
  };
  char line[512];
  std::snprintf(line, sizeof line,
                "%.4g,%.4g,%.6g,%.6g,%.6g,%.5g,%.5g,%.5g,%.5g,%.6g,%.6g,%.4g,%.4g,%.3g,%.4g,%.4g,",
                p.grain.youngs_modulus, p.speed, p.time_step, r.rayleigh_time, r.hertz_time,
                p.time_step / r.rayleigh_time, p.time_step / r.hertz_time,
                r.hertz_time / p.time_step, 2.0 * p.time_step / r.critical_time_step,
                restitution(r.grains), restitution(r.projectile), r.restitution_error,
                r.pack.energy_drift, r.pack.collisions_per_grain, r.peak_overlap_ratio,
                r.predicted_overlap_ratio);
  out << line << crater::to_string(r.cls) << ',' << crater::to_string(r.verdict) << ','
      << stopped_by(r) << '\n';
}

void sweep(const Options& o) {
  std::ofstream out(o.out);
  if (!out) throw std::runtime_error("cannot write " + o.out);
  write_header(out);
  const Grid grid = sweep_grid(o.quick);
  const auto start = std::chrono::steady_clock::now();
  for (double v : grid.speeds) {
    for (double e : grid.youngs) {
      crater::StabilityPoint p;
      p.grain.youngs_modulus = e;
      p.diameter = o.diameter;
      p.speed = v;
      const double t_r = crater::rayleigh_time(0.5 * o.diameter, p.grain);
      const bool soft = crater::too_soft_for_speed(p);
      int counts[4] = {0, 0, 0, 0};
      for (double f : grid.fractions) {
        p.time_step = f * t_r;
        const crater::StabilityReport r = crater::probe_stability(p, soft);
        ++counts[static_cast<int>(r.cls)];
        write_row(out, p, r);
      }
      const double s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::printf(
          "v = %5.2f m/s  E = %8.3g Pa: %2d stable %2d inaccurate %2d unstable %2d too soft"
          "  (%.1f s)\n",
          v, e, counts[0], counts[1], counts[2], counts[3], s);
      std::fflush(stdout);
    }
  }
  std::printf("wrote %s\n", o.out.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const auto code = parse(argc, argv, &o)) return *code;
  try {
    sweep(o);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "crater-stability-map: " << e.what() << "\n";
    return 1;
  }
}
