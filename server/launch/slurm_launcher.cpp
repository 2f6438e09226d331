#include "server/launch/slurm_launcher.hpp"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "crater/spec/bed_cache.hpp"
#include "server/launch/slurm_commands.hpp"

namespace craterd {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// The same for every job: its arguments come from sbatch's command line, so no path is ever
// quoted into shell code. They are the most times the job may resume after Slurm starts it again
// (a requeue: preemption, scontrol requeue, or this script at a time limit), scontrol, scancel,
// then srun's options, the solver and the solver's arguments.
constexpr const char* kScript = R"(#!/bin/sh
# Written by craterd: runs the job's solver under srun, then leaves the exit code in the job's
# directory for a daemon that did not see the job end before Slurm forgot it.
max_resumes=$1
scontrol=$2
scancel=$3
shift 3
restarts=${SLURM_RESTART_COUNT:-0}
rm -f exit_code
ended() {
  printf '%s\n' "$1" > exit_code.tmp && mv -f exit_code.tmp exit_code
  exit "$1"
}
checkpointed() { ls checkpoint-*.h5 >/dev/null 2>&1 || ls bed-checkpoint-*.h5 >/dev/null 2>&1; }
# Started again by Slurm: go on from the newest checkpoint, the event log from its last seq.
# Started over instead, the log would hold a second run.
if [ "$restarts" -gt 0 ]; then
  if [ "$restarts" -gt "$max_resumes" ]; then
    echo "slurm-job.sh: Slurm started the job again $restarts times, more than max_resumes ($max_resumes): not resumed again" >&2
    ended 1
  fi
  if ! checkpointed; then
    echo "slurm-job.sh: Slurm started the job again before its first checkpoint: not started over" >&2
    ended 1
  fi
  case " $* " in *" --resume "*) ;; *) set -- "$@" --resume "$PWD" ;; esac
fi
# Slurm's warning before the time limit (sbatch --signal=B:USR1@...): the solver's tasks get
# SIGTERM (from scancel: srun itself would kill them at a SIGTERM), checkpoint and exit 4, and the
# job requeues itself to resume; with no resume left the warning is ignored and the limit ends
# the job (TIMEOUT). Slurm may warn up to a minute early, even before srun has started the
# tasks, so the SIGTERM is sent again every few seconds until the solver has ended.
warned=0
pid=
stop_solver() {
  while kill -0 "$pid" 2>/dev/null; do
    "$scancel" --signal=TERM "$SLURM_JOB_ID" 2>/dev/null
    sleep 5
  done
}
on_warning() {
  warned=1
  if [ "$restarts" -lt "$max_resumes" ] && [ -n "$pid" ]; then stop_solver & fi
}
trap on_warning USR1
srun "$@" </dev/null &
pid=$!
if [ "$warned" = 1 ] && [ "$restarts" -lt "$max_resumes" ]; then stop_solver & fi
wait "$pid"
code=$?
while kill -0 "$pid" 2>/dev/null; do  # the trap interrupted wait: the solver still runs
  wait "$pid"
  code=$?
done
if [ "$warned" = 1 ] && [ "$code" = 4 ] && [ "$restarts" -lt "$max_resumes" ] && checkpointed; then
  "$scontrol" requeue "$SLURM_JOB_ID" && exit 0
fi
ended "$code"
)";

// What the launcher knows of its jobs, kept current by one thread: one squeue for all of them
// per poll interval, one scontrol per job that ended.
class SlurmQueue {
 public:
  struct View {
    bool started = false;
    int restarts = -1;  // times Slurm started it again (requeued); -1 until squeue showed it
    std::optional<ExitStatus> end;
  };

  SlurmQueue(const SlurmLauncherOptions& o, std::string squeue, std::string scontrol)
      : interval_(o.poll_interval),
        timeout_(o.command_timeout),
        squeue_(std::move(squeue)),
        scontrol_(std::move(scontrol)),
        thread_([this] { Run(); }) {}
  ~SlurmQueue() { Shutdown(); }
  SlurmQueue(const SlurmQueue&) = delete;
  SlurmQueue& operator=(const SlurmQueue&) = delete;

  void Shutdown() {
    {
      std::lock_guard lock(mutex_);
      stopping_ = true;
    }
    wake_.notify_all();
    if (thread_.joinable()) thread_.join();
  }

  void Track(const std::string& id, const fs::path& dir, const std::string& name) {
    std::lock_guard lock(mutex_);
    jobs_[id] = Job{dir, name, Clock::now(), {}};  // the next round (within interval_) asks
  }
  void Forget(const std::string& id) {
    std::lock_guard lock(mutex_);
    jobs_.erase(id);
  }
  View Get(const std::string& id) {
    std::lock_guard lock(mutex_);
    const auto it = jobs_.find(id);
    return it == jobs_.end() ? View{} : it->second.view;
  }

 private:
  struct Job {
    fs::path dir;
    std::string name;  // crater-<our job id>: tells our job from another that reused the id
    Clock::time_point tracked_at;
    View view;
  };

  void Run() {
    std::unique_lock lock(mutex_);
    while (!stopping_) {
      wake_.wait_for(lock, interval_, [&] { return stopping_; });
      if (stopping_) break;
      std::map<std::string, Job> watched;
      for (const auto& [id, job] : jobs_) {
        if (!job.view.end) watched.emplace(id, job);
      }
      if (watched.empty()) continue;
      lock.unlock();  // the commands may take a while; Poll must not wait for them
      Refresh(watched);
      lock.lock();
      for (auto& [id, job] : watched) {
        if (const auto it = jobs_.find(id); it != jobs_.end()) it->second.view = job.view;
      }
    }
  }

  void Refresh(std::map<std::string, Job>& watched) const {
    const auto taken_at = Clock::now();
    const CommandResult r =
        RunCommand({squeue_, "--me", "-h", "-t", "all", "-O", kSqueueFormat}, timeout_);
    if (r.exit_code != 0) return;  // slurmctld busy or restarting: the next round asks again
    const auto queue = ParseSqueue(r.out);
    for (auto& [id, job] : watched) {
      const auto it = queue.find(id);
      if (it != queue.end() && it->second.name == job.name) {
        // The scheduler counts a restart once the solver has logged where it resumed from.
        job.view.restarts = it->second.restarts;
        Update(id, job, it->second.state);
      } else if (job.tracked_at < taken_at) {  // absent from a list taken after we knew of it
        Vanished(id, job);
      }
    }
  }

  void Update(const std::string& id, Job& job, const std::string& state) const {
    const SlurmPhase phase = PhaseOf(state);
    if (phase == SlurmPhase::kRunning) job.view.started = true;
    if (phase != SlurmPhase::kEnded) return;
    const auto fields = ShowJob(id);
    if (!fields) return;  // scontrol did not answer: the next round asks again
    const auto field = [&](const char* key) {
      const auto f = fields->find(key);
      return f == fields->end() ? std::string() : f->second;
    };
    // A job squeue saw end (PREEMPTED, say) that Slurm has requeued since is not over.
    if (const std::string now = field("JobState");
        !now.empty() && PhaseOf(now) != SlurmPhase::kEnded)
      return;
    ExitStatus end = EndOf(state, field("ExitCode"), field("TimeLimit"));
    if (end.ended_by_batch_system == crater::v1::FAILED && std::atoi(field("Restarts").c_str()) > 0)
      end.batch_reason += ", after " + field("Restarts") + " requeue(s) resumed from checkpoints";
    if (!end.known) end = WithExitCodeFile(job.dir, end);
    job.view.started = job.view.started || end.ended_by_batch_system != crater::v1::CANCELLED;
    job.view.end = end;
  }

  // Not in squeue: Slurm forgot it after MinJobAge, or squeue missed it. scontrol may still
  // know it; otherwise the batch script's exit_code file tells how it ended.
  void Vanished(const std::string& id, Job& job) const {
    const auto fields = ShowJob(id);
    if (!fields) return;
    const auto name = fields->find("JobName");
    const auto state = fields->find("JobState");
    if (name != fields->end() && state != fields->end() && name->second == job.name) {
      Update(id, job, state->second);
      return;
    }
    ExitStatus unseen;
    unseen.ended_by_batch_system = crater::v1::FAILED;
    unseen.batch_reason =
        "the Slurm job ended unseen: Slurm no longer knows it and it left no exit code";
    job.view.end = WithExitCodeFile(job.dir, unseen);
    job.view.started = true;
  }

  // The job's fields; none when Slurm does not know the job (any more); nullopt when scontrol
  // could not answer.
  std::optional<std::map<std::string, std::string>> ShowJob(const std::string& id) const {
    const CommandResult r = RunCommand({scontrol_, "-o", "show", "job", id}, timeout_);
    if (r.exit_code == 0) return ParseScontrolJob(r.out);
    if (r.err.find("Invalid job id") != std::string::npos)
      return std::map<std::string, std::string>{};
    return std::nullopt;
  }

  // The exit code the batch script left, which settles the job by its code like a local run.
  static ExitStatus WithExitCodeFile(const fs::path& dir, ExitStatus otherwise) {
    std::ifstream file(dir / kExitCodeFile);
    int code = 0;
    if (!(file >> code)) return otherwise;
    ExitStatus status;
    status.known = true;
    status.exit_code = code;
    return status;
  }

  const std::chrono::milliseconds interval_;
  const std::chrono::milliseconds timeout_;
  const std::string squeue_;
  const std::string scontrol_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::map<std::string, Job> jobs_;
  std::thread thread_;  // last: it starts with everything above in place
};

namespace {

// One Slurm job; its state comes from the queue's cache.
class SlurmJob : public SolverProcess {
 public:
  SlurmJob(std::shared_ptr<SlurmQueue> queue, std::string slurm_id, std::string scancel,
           std::chrono::milliseconds timeout)
      : queue_(std::move(queue)),
        id_(std::move(slurm_id)),
        scancel_(std::move(scancel)),
        timeout_(timeout) {}
  ~SlurmJob() override { queue_->Forget(id_); }
  SlurmJob(const SlurmJob&) = delete;
  SlurmJob& operator=(const SlurmJob&) = delete;

  std::string handle() const override { return "slurm:" + id_; }
  bool Started() override { return queue_->Get(id_).started; }
  int Restarts() override { return queue_->Get(id_).restarts; }
  std::optional<ExitStatus> Poll() override { return queue_->Get(id_).end; }

  // scancel sends SIGTERM to every step, and SIGKILL after the cluster's KillWait; forcing
  // sends SIGKILL to the batch script as well.
  void Stop(bool force) override {
    if (queue_->Get(id_).end) return;
    std::vector<std::string> argv{scancel_};
    if (force) argv.insert(argv.end(), {"--signal=KILL", "--full"});
    argv.push_back(id_);
    RunCommand(argv, timeout_);
  }

 private:
  std::shared_ptr<SlurmQueue> queue_;
  std::string id_;
  std::string scancel_;
  std::chrono::milliseconds timeout_;
};

std::string JobName(const LaunchRequest& r) { return "crater-" + r.job_id; }

std::string ReadText(const fs::path& path) {
  std::ifstream file(path);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

void WriteScript(const fs::path& path) {
  std::ofstream file(path, std::ios::trunc);
  file << kScript;
  if (!file.flush()) throw std::runtime_error("cannot write " + path.string());
}

std::string FirstLine(const std::string& text) {
  const std::string line = text.substr(0, text.find('\n'));
  return line.empty() ? "no message" : line;
}

}  // namespace

SlurmLauncher::SlurmLauncher(SlurmLauncherOptions options)
    : options_(std::move(options)),
      queue_(std::make_shared<SlurmQueue>(options_, Tool("squeue"), Tool("scontrol"))) {}

SlurmLauncher::~SlurmLauncher() { queue_->Shutdown(); }

std::string SlurmLauncher::Tool(const std::string& name) const {
  return options_.bin_dir.empty() ? name : (fs::path(options_.bin_dir) / name).string();
}

// The warning comes soon enough to checkpoint at the next list rebuild, and at most half the
// limit before it (Slurm checks limits and warnings only about every 30 s).
int SlurmLauncher::WarningSeconds(int time_limit_minutes) const {
  return std::max(1, std::min(options_.warning_seconds, time_limit_minutes * 60 / 2));
}

std::vector<std::string> SlurmLauncher::SbatchArguments(const LaunchRequest& r,
                                                        int time_limit_minutes) const {
  const SlurmLauncherOptions& o = options_;
  std::vector<std::string> args{
      Tool("sbatch"),
      "--parsable",
      "--job-name=" + JobName(r),
      "--chdir=" + r.job_dir.string(),
      "--ntasks=" + std::to_string(o.ranks),
      "--time=" + std::to_string(time_limit_minutes),
      "--requeue",  // started again, the script resumes from the job's checkpoint
      "--signal=B:USR1@" + std::to_string(WarningSeconds(time_limit_minutes)),
      "--open-mode=append",
      "--output=" + r.stdout_path.string(),
      "--error=" + r.stderr_path.string()};
  if (!o.partition.empty()) args.push_back("--partition=" + o.partition);
  if (!o.account.empty()) args.push_back("--account=" + o.account);
  args.insert(args.end(), o.sbatch_options.begin(), o.sbatch_options.end());
  args.insert(args.end(), {(r.job_dir / kBatchScript).string(), std::to_string(o.max_resumes),
                           Tool("scontrol"), Tool("scancel")});
  args.insert(args.end(), o.srun_options.begin(), o.srun_options.end());
  args.insert(args.end(), {o.solver_path, "--spec", r.spec.string(), "--out", r.job_dir.string(),
                           "--events", r.events.string(), "--bed-cache", r.bed_cache.string()});
  if (r.bed_only) args.emplace_back("--bed-only");
  if (r.resume) args.insert(args.end(), {"--resume", r.job_dir.string()});
  return args;
}

std::unique_ptr<SolverProcess> SlurmLauncher::Launch(const LaunchRequest& r) {
  WriteScript(r.job_dir / kBatchScript);
  std::error_code ignored;
  fs::remove(r.job_dir / kExitCodeFile, ignored);
  const bool prepares_bed =
      r.bed_hash.empty() || !fs::exists(crater::cached_bed_file(r.bed_cache, r.bed_hash), ignored);
  const int minutes = TimeLimitMinutes(
      options_.time_limit, MaxParticleSteps(ReadText(r.spec), prepares_bed, r.bed_only));
  const CommandResult result =
      RunCommand(SbatchArguments(r, minutes), options_.command_timeout, options_.environment);
  if (result.exit_code != 0) {
    throw std::runtime_error("sbatch refused the job: " +
                             (result.error.empty() ? FirstLine(result.err) : result.error));
  }
  const auto id = ParseSbatchJobId(result.out);
  if (!id) throw std::runtime_error("sbatch printed no job id: " + FirstLine(result.out));
  queue_->Track(*id, r.job_dir, JobName(r));
  return std::make_unique<SlurmJob>(queue_, *id, Tool("scancel"), options_.command_timeout);
}

std::unique_ptr<SolverProcess> SlurmLauncher::Adopt(const LaunchRequest& r,
                                                    const std::string& handle) {
  const std::string prefix = "slurm:";
  if (handle.rfind(prefix, 0) != 0) return nullptr;
  const std::string id = handle.substr(prefix.size());
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos) return nullptr;
  queue_->Track(id, r.job_dir, JobName(r));
  return std::make_unique<SlurmJob>(queue_, id, Tool("scancel"), options_.command_timeout);
}

}  // namespace craterd
