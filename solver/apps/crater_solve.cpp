// crater-solve: runs one impact scene, on one rank or under mpirun / srun on several.
//   [mpirun -n K] crater-solve --spec SCENE.json --out DIR [--bed BED.h5] [--bed-cache DIR]
//                              [--events LOG] [--bed-only]
//   [mpirun -n K] crater-solve --resume DIR [--events LOG]
// Prepares the bed (or loads a saved one), runs the impact, and writes DIR/result.h5 (H5MD),
// DIR/result.xmf (ParaView), DIR/summary.json and DIR/crater.json (the crater's height-change
// map and profile for the web dashboard). A bed it prepares is saved as DIR/bed.h5,
// or as <bed-cache>/<bed hash>.h5 so that impacts sharing a bed spec reuse it, with a
// <bed hash>.json beside it describing the bed (crater.v1.BedInfo). --bed-only stops once the
// bed is prepared (or found in the cache). While the bed is prepared and while the impact runs,
// checkpoints go to DIR/bed-checkpoint-<step>.h5 and DIR/checkpoint-<step>.h5 every
// numerics.checkpoint_interval of wall time and on SIGTERM, SIGINT or SIGUSR1 (the one to send
// mpirun: observers/stop_signal.hpp); --resume DIR continues
// from the newest good one there (the impact's, else the bed's), with the spec it holds
// (docs/engine.md, "Checkpoints"), and they are removed once the results are written. With
// --events, rank 0 appends the run's events (state, progress, kinematics, θ slices, summary) to LOG
// in the format of proto/crater/v1/events.proto, for the server to stream. Exit codes: 0 done, 2
// bad arguments or spec, 3 numerical instability, 4 stopped by a signal (a cancelled job:
// the run ends cleanly at the next poll, writing no result but a checkpoint of the bed or impact
// when checkpoints are on), 1 other failure.
#include <google/protobuf/util/json_util.h>
#include <sys/statvfs.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <utility>

#include "command_line.hpp"
#include "crater/admission/scene_validation.hpp"
#include "crater/admission/time_step.hpp"
#include "crater/bed_checkpoint.hpp"
#include "crater/bed_preparation.hpp"
#include "crater/files/atomic_output.hpp"
#include "crater/files/file_sha256.hpp"
#include "crater/impact_run.hpp"
#include "crater/io/bed_file.hpp"
#include "crater/io/checkpoint_file.hpp"
#include "crater/io/h5md_writer.hpp"
#include "crater/mpi/mpi_communicator.hpp"
#include "crater/observers/stop_signal.hpp"
#include "crater/parallel/bed_distribution.hpp"
#include "crater/run/bed_source.hpp"
#include "crater/run/run_reporter.hpp"
#include "crater/run_plan.hpp"
#include "crater/simulation/simulation.hpp"
#include "crater/spec/bed_cache.hpp"
#include "crater/spec/bed_cache_files.hpp"
#include "crater/spec/crater_map_json.hpp"
#include "crater/spec/event_log.hpp"
#include "crater/spec/spec_adapter.hpp"
#include "crater/spec/summary_json.hpp"
#include "crater/v1/summary.pb.h"

namespace fs = std::filesystem;

namespace {

struct Arguments {
  std::string spec;
  fs::path out;
  std::optional<fs::path> bed;
  std::optional<fs::path> bed_cache;
  std::optional<fs::path> events;
  std::optional<fs::path> resume;  // a job directory with checkpoints
  bool bed_only = false;
};

constexpr const char* kHelp =
    "Prepares the bed (or loads one), runs the impact and writes DIR/result.h5, result.xmf,\n"
    "summary.json and crater.json. On several ranks: mpirun -n K crater-solve ...\n"
    "  --spec SCENE.json   the scene (crater.v1.SceneSpec as JSON; deploy/scenes/)\n"
    "  --out DIR           where the results go (created)\n"
    "  --bed BED.h5        use this prepared bed instead of preparing one\n"
    "  --bed-cache DIR     keep prepared beds in DIR by bed hash, and reuse them\n"
    "  --events LOG        append the run's events to LOG (for craterd)\n"
    "  --bed-only          stop once the bed is prepared (or found in the cache)\n"
    "  --resume DIR        continue the run whose checkpoints are in DIR (results go there too)\n"
    "  --help, -h          this text;  --version  the version\n"
    "exit codes: 0 done, 1 other failure, 2 bad arguments or spec, 3 numerical instability,\n"
    "4 stopped by SIGTERM, SIGINT or SIGUSR1 (a cancelled job; under mpirun send SIGUSR1)\n";

// Returns the exit code when there is nothing to run (help, version, a usage mistake); only the
// first rank of a launch speaks, as MPI is not started yet.
std::optional<int> parse_arguments(int argc, char** argv, Arguments* a) {
  crater::apps::CommandLine cli(
      "crater-solve",
      "--spec SCENE.json --out DIR [--bed BED.h5] [--bed-cache DIR] [--events LOG] [--bed-only]\n"
      "       crater-solve --resume DIR [--events LOG]",
      kHelp);
  std::string out, bed, bed_cache, events, resume;
  cli.value("--spec", &a->spec);
  cli.value("--out", &out);
  cli.value("--bed", &bed);
  cli.value("--bed-cache", &bed_cache);
  cli.value("--events", &events);
  cli.flag("--bed-only", &a->bed_only);
  cli.value("--resume", &resume);
  cli.set_quiet(!crater::apps::first_rank_of_launch());
  if (const auto code = cli.parse(argc, argv)) return code;
  if (!events.empty()) a->events = events;
  if (!resume.empty()) {  // the spec comes from the checkpoint, the results go beside it
    a->resume = resume;
    a->out = out.empty() ? fs::path(resume) : fs::path(out);
    return std::nullopt;
  }
  if (a->spec.empty() || out.empty()) return cli.usage_error("--spec and --out are required");
  a->out = out;
  if (!bed.empty()) a->bed = bed;
  if (!bed_cache.empty()) a->bed_cache = bed_cache;
  return std::nullopt;
}

// The bed's source and destination, from the command line (run/bed_source.hpp).
crater::BedSource bed_source(const Arguments& args) {
  return {args.bed, args.bed_cache, args.out, args.bed_only};
}

void write_text_file(const fs::path& path, const std::string& text) {
  crater::io::AtomicOutput out(path);
  {
    std::ofstream file(out.temporary_path());
    file << text;
    if (!file) throw std::runtime_error("cannot write " + out.temporary_path().string());
  }
  out.commit();
}

// The spec file resolved (run_plan.hpp); resolve's refusals name the file as the adapter's do.
crater::RunPlan resolve_scene_file(const fs::path& path) {
  const crater::SceneConfig asked = crater::load_scene_file(path.string());
  try {
    return crater::resolve(asked);
  } catch (const crater::SpecError& error) {
    throw crater::SpecError(error.field(), path.string() + ": " + error.what());
  }
}

// result.h5 (+ .xmf), summary.json and crater.json, then the job's final events: the results
// are in place before the job is declared done.
void write_results(const fs::path& out, const crater::RunResult& result,
                   const crater::RunReporter& reporter) {
  crater::io::write_result_h5md(out / "result.h5", result);
  crater::io::remove_checkpoints(out);  // the run is done: nothing to resume
  write_text_file(out / "summary.json", crater::summary_json(result));
  // The crater's shape for the web dashboard, which does not read HDF5.
  write_text_file(out / "crater.json",
                  crater::crater_map_json(result.height_maps, result.crater_profile));
  reporter.summary(result);
  // The checksum in the final event: a reader of the log alone (GetJob before the daemon has
  // settled the job in its store) shows SUCCEEDED with the checksum the store will hold.
  reporter.succeeded_with_result(
      reporter.has_event_log() ? crater::io::file_sha256(out / "result.h5") : "");
}

// The run's one-paragraph account on stdout (rank 0).
void report(const Arguments& args, const crater::RunResult& result,
            const crater::Communicator& comm);

// The impact on the bed just obtained, unless the run stops at the bed.
int impact_after_bed(const Arguments& args, const crater::RunPlan& plan,
                     const crater::PreparedBed& bed, double preparation_seconds,
                     const crater::RunReporter& reporter) {
  const crater::Communicator& comm = reporter.comm();
  if (args.bed_only) {
    reporter.state(crater::v1::SUCCEEDED);
    if (comm.is_root()) std::printf("bed ready (%.1f s)\n", preparation_seconds);
    return 0;
  }
  reporter.state(crater::v1::RUNNING, "", "impact");
  crater::RunResult result = crater::run_impact(
      plan, bed, reporter.impact_listener(), comm,
      crater::io::checkpoint_sink(args.out, plan.scene.numerics.checkpoint_interval));
  if (!comm.is_root()) return 0;
  result.statistics.preparation_wall_seconds = preparation_seconds;
  write_results(args.out, result, reporter);
  report(args, result, comm);
  return 0;
}

int run(const Arguments& args, crater::RunReporter& reporter) {
  const crater::Communicator& comm = reporter.comm();
  if (args.events) {
    reporter.open_event_log(*args.events);
    reporter.state(crater::v1::RUNNING, "", "bed");
  }
  const crater::RunPlan plan = resolve_scene_file(args.spec);
  const crater::SceneConfig& scene = plan.scene;
  if (comm.is_root()) {
    // The model reductions' warnings follow the time step's (run_plan.hpp).
    for (std::size_t i = plan.time_step.warnings.size(); i < plan.warnings.size(); ++i) {
      std::printf("model: %s\n", plan.warnings[i].c_str());
    }
    fs::create_directories(args.out);
  }
  if (args.bed_only && crater::bed_already_cached(bed_source(args), scene, reporter)) {
    reporter.state(crater::v1::SUCCEEDED);
    return 0;
  }
  const auto wall_start = std::chrono::steady_clock::now();
  const crater::PreparedBed bed = crater::obtain_bed(bed_source(args), scene, reporter);
  const double preparation_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return impact_after_bed(args, plan, bed, args.bed ? 0.0 : preparation_seconds, reporter);
}

// A bed checkpoint is resumed only as the bed its label names: the one its own spec resolves to
// here, and --spec's when given (craterd passes the job's).
void check_same_bed(const Arguments& args, const fs::path& checkpoint,
                    const crater::BedRunState& st, const crater::SceneConfig& scene) {
  const std::string here = crater::bed_spec_hash(scene);
  if (here != st.label.bed_hash) {
    throw crater::SpecError("spec", "the bed checkpoint " + checkpoint.string() + " is of bed " +
                                        st.label.bed_hash + ", but its spec resolves to bed " +
                                        here + " in this build: it cannot be resumed");
  }
  if (args.spec.empty()) return;
  const std::string asked = crater::bed_spec_hash(resolve_scene_file(args.spec).scene);
  if (asked != st.label.bed_hash) {
    throw crater::SpecError("spec", "the bed checkpoint " + checkpoint.string() +
                                        " is of another scene's bed (bed hash " +
                                        st.label.bed_hash + ") than " + args.spec + "'s (" + asked +
                                        "): refusing to resume it");
  }
}

// --resume of a run interrupted while it prepared its bed: the preparation goes on from the
// newest good bed checkpoint, the bed is saved where the run would have saved it, and the impact
// follows unless the run was --bed-only.
int resume_bed_preparation(const Arguments& args, crater::RunReporter& reporter) {
  const crater::Communicator& comm = reporter.comm();
  const crater::ProgressCallback progress = reporter.progress_after(args.events);
  if (args.events) {
    reporter.open_event_log(*args.events);
    reporter.state(crater::v1::RUNNING, "", "bed");
  }
  const crater::io::LoadedCheckpoint loaded = crater::io::load_newest_bed_checkpoint(*args.resume);
  const crater::ImpactCheckpoint& c = loaded.checkpoint;
  const crater::BedRunState st = crater::bed_checkpoint_state(c);
  const crater::RunPlan plan = crater::resolve(crater::scene_from_json(c.spec_json));
  check_same_bed(args, loaded.path, st, plan.scene);
  Arguments run_args = args;
  run_args.bed_only = st.label.bed_only;
  if (comm.is_root()) {
    for (const auto& why : loaded.skipped) std::printf("warning: skipped %s\n", why.c_str());
    std::ostringstream m;
    m << "resumed from step " << c.step << " (t = " << 1e3 * c.time << " ms) of the bed's "
      << c.phase << ", " << loaded.path.filename().string() << ", taken on " << c.ranks
      << " rank(s)";
    reporter.progress({c.phase, c.step, c.time, 0.0, -1.0, m.str()});
    if (c.ranks != comm.size()) {
      std::printf(
          "warning: the bed checkpoint was taken on %d rank(s), resumed on %d: the bed differs "
          "from the uninterrupted preparation's by round-off\n",
          c.ranks, comm.size());
    }
  }
  crater::BedCheckpoints checkpoints = crater::bed_checkpoints(bed_source(run_args), plan.scene);
  checkpoints.label = st.label;
  crater::BedPreparationReport report;
  crater::PreparedBed bed =
      crater::resume_bed(plan.scene, c, progress, &report, comm, &checkpoints);
  bed.bed_spec_json = crater::bed_spec_key(plan.scene);
  crater::save_bed(bed, report, plan.scene, st.label.bed_file, bed_source(run_args), comm);
  return impact_after_bed(run_args, plan, bed, report.wall_seconds, reporter);
}

// --resume: every rank reads the newest good checkpoint and takes its part; with no impact
// checkpoint yet, the bed preparation's.
int resume(const Arguments& args, crater::RunReporter& reporter) {
  const crater::Communicator& comm = reporter.comm();
  if (crater::io::checkpoint_files(*args.resume).empty() &&
      !crater::io::bed_checkpoint_files(*args.resume).empty()) {
    return resume_bed_preparation(args, reporter);
  }
  crater::StreamedSteps logged;
  if (args.events) {
    if (comm.is_root()) logged = crater::streamed_impact_steps(*args.events);
    reporter.open_event_log(*args.events);
    reporter.state(crater::v1::RUNNING, "", "impact");
  }
  const crater::io::LoadedCheckpoint loaded = crater::io::load_newest_checkpoint(*args.resume);
  const crater::ImpactCheckpoint& c = loaded.checkpoint;
  const crater::RunPlan plan = crater::resolve(crater::scene_from_json(c.spec_json));
  if (comm.is_root()) {
    for (const auto& why : loaded.skipped) std::printf("warning: skipped %s\n", why.c_str());
    std::ostringstream m;
    m << "resumed from step " << c.step << " (t = " << 1e3 * c.time << " ms) of "
      << loaded.path.filename().string() << ", taken on " << c.ranks << " rank(s)";
    reporter.progress({"impact", c.step, c.time, 0.0, -1.0, m.str()});
  }
  crater::RunResult result = crater::resume_impact(
      plan, c, reporter.impact_listener(logged), comm,
      crater::io::checkpoint_sink(args.out, plan.scene.numerics.checkpoint_interval));
  if (!comm.is_root()) return 0;
  write_results(args.out, result, reporter);
  report(args, result, comm);
  return 0;
}

void report(const Arguments& args, const crater::RunResult& result,
            const crater::Communicator& comm) {
  const auto& o = result.observables;
  std::printf(
      "impact done (%s): delta = %.5f m, D_c = %.5f m, D_0 = %.5f m, t_c = %.5f s, "
      "rebound = %.6f m, a_y,peak = %.2f g\n",
      result.statistics.stop_reason.c_str(), o.penetration_depth, o.crater_diameter,
      o.crater_diameter_zero, o.stopping_time, o.rebound, o.peak_acceleration_g);
  std::printf("%lld grains x %lld steps on %d rank(s) in %.2f s: %.3g particle-steps/s\n",
              static_cast<long long>(result.statistics.grains),
              static_cast<long long>(result.statistics.steps), comm.size(),
              result.statistics.wall_seconds, result.statistics.particle_steps_per_second);
  for (const auto& w : result.warnings) std::printf("warning: %s\n", w.c_str());
  std::printf("results in %s\n", args.out.string().c_str());
}

// A failure on a disk with (almost) no room left says so: the error itself may only say that a
// write failed (HDF5), or name the file but not the disk (issue 32). `out` is the results'
// directory.
std::string disk_note(const fs::path& out, const std::string& what) {
  struct statvfs s {};
  if (out.empty() || ::statvfs(out.c_str(), &s) != 0) return what;
  const auto free = static_cast<double>(s.f_bavail) * static_cast<double>(s.f_frsize);
  if (free >= 4.0 * 1024 * 1024) return what;
  char note[160];
  std::snprintf(note, sizeof note, "; the disk holding %s is full (%.0f kB free)",
                out.string().c_str(), free / 1024.0);
  return what + note;
}

// Errors that every rank meets alike (the spec) are reported once; any other error on one
// rank ends the whole job, since the others would wait for it forever.
int fail(const Arguments& args, const crater::RunReporter& reporter, bool same_on_all_ranks,
         int code, const std::string& reported) {
  const crater::Communicator& comm = reporter.comm();
  const std::string what = code == 1 ? disk_note(args.out, reported) : reported;
  if (!same_on_all_ranks || comm.is_root())
    std::fprintf(stderr, "crater-solve: %s\n", what.c_str());
  std::fflush(stderr);
  try {
    reporter.state(crater::v1::FAILED, what);
  } catch (const std::exception&) {  // the log itself failed: stderr has the reason
  }
  if (!same_on_all_ranks && comm.size() > 1) MPI_Abort(MPI_COMM_WORLD, code);
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  // The command line before MPI: --help and --version answer at once and start nothing.
  Arguments args;
  if (const auto code = parse_arguments(argc, argv, &args)) return *code;
  crater::MpiSession mpi(&argc, &argv);
  const crater::MpiCommunicator comm;
  crater::RunReporter reporter(comm);
  crater::install_stop_signal_handlers();
  try {
    return args.resume ? resume(args, reporter) : run(args, reporter);
  } catch (const crater::SpecError& e) {
    return fail(args, reporter, true, 2, std::string("invalid spec: ") + e.what());
  } catch (const crater::UnstableTimeStep& e) {
    return fail(args, reporter, true, 2, std::string("invalid spec: ") + e.what());
  } catch (const crater::NumericalInstability& e) {
    return fail(args, reporter, true, 3, e.what());
  } catch (const crater::RunStopped& e) {
    // Not a failure: whoever sent the signal (the service cancelling the job) records the end.
    reporter.close_event_log();
    return fail(args, reporter, true, 4, e.what());
  } catch (const std::exception& e) {
    return fail(args, reporter, false, 1, e.what());
  }
}
