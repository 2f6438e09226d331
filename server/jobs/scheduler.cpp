#include "server/jobs/scheduler.hpp"

#include <cstdio>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <utility>
#include <vector>

#include "crater/files/checkpoint_names.hpp"
#include "crater/spec/bed_cache.hpp"
#include "crater/spec/event_log.hpp"
#include "server/jobs/fair_share.hpp"
#include "server/jobs/job_outcome.hpp"
#include "server/jobs/result_integrity.hpp"

namespace craterd {

using crater::v1::Job;
using crater::v1::JobState;

Scheduler::Scheduler(SchedulerOptions options, JobStore& store, Launcher& launcher,
                     EventRelay& relay, JobLayout layout)
    : options_(std::move(options)),
      store_(store),
      launcher_(launcher),
      relay_(relay),
      layout_(std::move(layout)),
      thread_(options_.poll_interval) {}

Scheduler::~Scheduler() { Stop(); }

void Scheduler::Start() {
  {
    std::lock_guard lock(mutex_);
    Recover();
  }
  thread_.Start([this] { Run(); });
}

void Scheduler::Stop() { thread_.Stop(); }

void Scheduler::Wake() { thread_.Wake(); }

CancelOutcome Scheduler::Cancel(const std::string& job_id, const std::string& by) {
  std::lock_guard lock(mutex_);
  if (const auto it = running_.find(job_id); it != running_.end()) {
    Running& run = it->second;
    if (run.cancelled_by.empty()) {
      run.cancelled_by = by;
      run.kill_at = std::chrono::steady_clock::now() + options_.cancel_grace;
      run.process->Stop(false);
    }
    return CancelOutcome::kStopping;
  }
  const auto job = store_.Get(job_id);
  if (!job) return CancelOutcome::kNotFound;
  if (job->state() != crater::v1::QUEUED) return CancelOutcome::kAlreadyEnded;
  End(job_id, crater::v1::CANCELLED, "cancelled by " + by + " while queued");
  return CancelOutcome::kCancelled;
}

namespace {

constexpr const char* kResumePhase = "resume";  // the daemon's progress event before a resume

int ResumesSoFar(const std::filesystem::path& events) {
  int resumes = 0;
  crater::for_each_event(events, [&resumes](crater::v1::JobEvent&& e) {
    resumes += e.has_progress() && e.progress().phase() == kResumePhase ? 1 : 0;
  });
  return resumes;
}

// "step N (checkpoint-N.h5)" from a checkpoint's file name (io/checkpoint_file.hpp names them
// checkpoint-<step>.h5), "bed step N (bed-checkpoint-N.h5)" for a bed preparation's; the
// solver's own log event adds the simulated time.
std::string ResumedFrom(const std::string& checkpoint) {
  const std::string suffix = ".h5";
  for (const std::string prefix : {"checkpoint-", "bed-checkpoint-"}) {
    const bool named = checkpoint.size() > prefix.size() + suffix.size() &&
                       checkpoint.compare(0, prefix.size(), prefix) == 0;
    if (!named) continue;
    const std::string step =
        checkpoint.substr(prefix.size(), checkpoint.size() - prefix.size() - suffix.size());
    return (prefix[0] == 'b' ? "bed step " : "step ") + step + " (" + checkpoint + ")";
  }
  return checkpoint;
}

struct SolverResumes {
  std::vector<std::string> checkpoints;  // oldest first
  std::uint64_t back_seq;
};

// The solver's own "resumed from step N (t = … ms) of [the bed's PHASE, ]FILE.h5, taken on …"
// events (crater_solve.cpp) after a seq, by the checkpoint file each names, and the last one's
// seq (or after_seq when there is none).
SolverResumes SolverResumesAfter(const std::filesystem::path& events, std::uint64_t after_seq) {
  SolverResumes found{{}, after_seq};
  const std::string prefix = "resumed from step ";
  crater::for_each_event(events, [&](crater::v1::JobEvent&& e) {
    const std::string& m = e.progress().message();
    if (e.seq() <= after_seq || !e.has_progress() || m.compare(0, prefix.size(), prefix) != 0)
      return;
    const auto end = m.find(".h5");
    const auto start = end == std::string::npos ? end : m.rfind(' ', end);
    found.checkpoints.push_back(start == std::string::npos ? m
                                                           : m.substr(start + 1, end + 2 - start));
    found.back_seq = e.seq();
  });
  return found;
}

// The checkpoint crater-solve --resume would start from: the impact's newest, else (the job
// died while it prepared its bed) the bed preparation's; empty when there is none.
std::string NewestCheckpoint(const std::filesystem::path& job_dir) {
  for (const auto& files :
       {crater::io::checkpoint_files(job_dir), crater::io::bed_checkpoint_files(job_dir)}) {
    if (!files.empty()) return files.front().filename().string();
  }
  return "";
}

}  // namespace

// One round of the thread.
void Scheduler::Run() {
  std::lock_guard lock(mutex_);
  try {
    ReapEnded();
    StartQueued();
  } catch (const std::exception& e) {
    // A store or file error must not kill the scheduler; the next round retries. On a full
    // disk the reserve is given up first, so that the retry has room (issue 32).
    if (options_.disk && options_.disk->Low() && options_.disk->Release()) {
      std::fprintf(stderr, "craterd: %s: %s; the disk reserve is released to record it\n",
                   options_.disk->Describe().c_str(), e.what());
    }
  }
}

// Jobs the store says are RUNNING, and QUEUED ones a launcher already holds (waiting in a batch
// queue), belong to solvers a previous daemon started.
void Scheduler::Recover() {
  for (const JobState state : {crater::v1::RUNNING, crater::v1::QUEUED}) {
    for (const Job& job : store_.WithState(state)) {
      const std::string handle = store_.Handle(job.id());
      if (handle.empty()) continue;  // a QUEUED job not handed to a launcher yet
      auto process = launcher_.Adopt(RequestFor(job), handle);
      if (process) {
        running_[job.id()] = RunningFor(job, std::move(process));
        running_[job.id()].started = state == crater::v1::RUNNING;
        running_[job.id()].restarts = -1;
        // What the log holds now was counted by a previous daemon (or never will be).
        if (const auto last = crater::last_event(layout_.events(job.id())))
          running_[job.id()].resume_event_seq = last->seq();
      } else if (state != crater::v1::RUNNING || !Resume(job)) {
        Settle(job.id(), RunningFor(job, nullptr), ExitStatus{});
      }
    }
  }
}

// Relaunched here, before any queued job starts, the job keeps its place ahead of newer work.
// Each resume is announced in the job's log first, so that a solver that dies at once still
// counts and a job that keeps dying ends FAILED.
bool Scheduler::Resume(const Job& job) {
  const std::string& id = job.id();
  // A bed job (PrepareBed) and an impact job alike, as long as the solver left a checkpoint.
  const std::string checkpoint = NewestCheckpoint(layout_.dir(id));
  if (checkpoint.empty()) return false;
  // A solver that ended the job itself (its log says so) is settled as it ended.
  if (const auto last = crater::last_event(layout_.events(id));
      last && crater::is_terminal(*last)) {
    return false;
  }
  const int done = ResumesSoFar(layout_.events(id));
  if (done >= options_.max_resumes) {
    End(id, crater::v1::FAILED,
        "the solver ended while the daemon was down, after " + std::to_string(done) +
            " resumes from its checkpoints; not resumed again");
    return true;
  }
  crater::v1::JobEvent announce;
  announce.mutable_progress()->set_phase(kResumePhase);
  announce.mutable_progress()->set_fraction_done(-1.0);
  announce.mutable_progress()->set_message(
      "the solver ended while the daemon was down: resumed from " + checkpoint + " (resume " +
      std::to_string(done + 1) + " of at most " + std::to_string(options_.max_resumes) + ")");
  const std::uint64_t announced = crater::append_event(layout_.events(id), announce);
  LaunchRequest request = RequestFor(job);
  request.resume = true;
  try {
    Running& run = running_[id] = RunningFor(job, launcher_.Launch(request));
    run.started = run.process->Started();
    run.resume_event_seq = announced;  // the solver's own "resumed from" comes after it
    run.own_resume_unlogged = true;
    store_.MarkResumed(id, run.process->handle(), ResumedFrom(checkpoint));
  } catch (const std::exception& e) {
    running_.erase(id);
    End(id, crater::v1::FAILED, std::string("cannot resume the job: ") + e.what());
  }
  relay_.Notify(id);
  return true;
}

void Scheduler::ReapEnded() {
  const auto now = std::chrono::steady_clock::now();
  for (auto it = running_.begin(); it != running_.end();) {
    Running& run = it->second;
    if (!run.cancelled_by.empty() && now >= run.kill_at) run.process->Stop(true);
    if (!run.started && run.process->Started()) {
      store_.MarkRunning(it->first, run.process->handle());
      run.started = true;
    }
    NoteRequeues(it->first, run);
    if (const auto status = run.process->Poll()) {
      Settle(it->first, run, *status);
      it = running_.erase(it);
    } else {
      ++it;
    }
  }
}

// A job the batch system requeued and starts again resumes from its newest checkpoint (the
// Slurm job's script passes --resume): the store counts it as a resume, like the daemon's own,
// once the solver has named in its log the checkpoint it resumed from (by the time the daemon
// sees the job run again, the solver may have written a newer one). The count is Slurm's, so a
// requeue seen only once the job runs again still counts once.
void Scheduler::NoteRequeues(const std::string& id, Running& run) {
  const int restarts = run.process->Restarts();
  if (restarts < 0) return;
  if (run.restarts < 0) run.restarts = restarts;
  if (run.restarts >= restarts) return;
  const SolverResumes logged = SolverResumesAfter(layout_.events(id), run.resume_event_seq);
  run.resume_event_seq = logged.back_seq;
  for (const std::string& checkpoint : logged.checkpoints) {
    if (std::exchange(run.own_resume_unlogged, false)) continue;
    store_.MarkResumed(id, run.process->handle(), ResumedFrom(checkpoint));
    if (++run.restarts == restarts) break;
  }
}

// One job at a time, each in fair-share order (fair_share.hpp) of what is still queued.
void Scheduler::StartQueued() {
  if (static_cast<int>(running_.size()) >= options_.max_concurrent_jobs) return;
  if (options_.disk) {
    options_.disk->Replenish();
    const bool low = options_.disk->Low();
    if (low && !disk_low_)
      std::fprintf(stderr, "craterd: %s: no queued job starts until there is room\n",
                   options_.disk->Describe().c_str());
    disk_low_ = low;
    if (low) return;
  }
  const std::vector<Job> queued = store_.WithState(crater::v1::QUEUED);
  std::set<std::string> tried;  // a job whose launch failed ended FAILED: never try it twice
  while (static_cast<int>(running_.size()) < options_.max_concurrent_jobs) {
    std::map<std::string, int> launched;
    for (const auto& [id, run] : running_) ++launched[run.owner];
    const Job* next = nullptr;
    for (const std::size_t i : FairShareOrder(queued, launched, last_start_)) {
      const Job& job = queued[i];
      if (running_.count(job.id()) || tried.count(job.id())) continue;  // launched, or tried
      if (BedBeingPrepared(job)) continue;  // later jobs may start; this one waits for the bed
      next = &job;
      break;
    }
    if (next == nullptr) return;
    tried.insert(next->id());
    last_start_[next->owner()] = ++start_counter_;
    StartJob(*next);
  }
}

bool Scheduler::BedBeingPrepared(const Job& job) const {
  if (job.bed_hash().empty()) return false;
  bool shared = false;
  for (const auto& [id, run] : running_) shared = shared || run.bed_hash == job.bed_hash();
  // The solver saves the bed atomically (temporary file, then rename): once the file exists it
  // is complete, and the waiting job loads it.
  std::error_code error;
  return shared && !std::filesystem::exists(
                       crater::cached_bed_file(options_.bed_cache, job.bed_hash()), error);
}

void Scheduler::StartJob(const Job& job) {
  std::unique_ptr<SolverProcess> process;
  try {
    process = launcher_.Launch(RequestFor(job));
  } catch (const std::exception& e) {
    End(job.id(), crater::v1::FAILED, e.what());
    return;
  }
  // Tracked before the store is told, so that a store error cannot make the next round start a
  // second solver for the same job.
  Running& run = running_[job.id()] = RunningFor(job, std::move(process));
  run.started = run.process->Started();
  if (run.started) {
    store_.MarkRunning(job.id(), run.process->handle());
  } else {
    store_.MarkLaunched(job.id(), run.process->handle());
  }
}

Scheduler::Running Scheduler::RunningFor(const Job& job,
                                         std::unique_ptr<SolverProcess> process) const {
  Running run;
  run.process = std::move(process);
  run.bed_hash = job.bed_hash();
  run.bed_only = job.kind() == crater::v1::BED;
  run.owner = job.owner();
  return run;
}

void Scheduler::Settle(const std::string& id, const Running& run, const ExitStatus& status) {
  const std::filesystem::path bed_json =
      run.bed_only && !run.bed_hash.empty()
          ? crater::cached_bed_info_file(options_.bed_cache, run.bed_hash)
          : "";
  Outcome outcome =
      DecideOutcome(EndedRun{status, run.cancelled_by, layout_.events(id), layout_.summary(id),
                             bed_json, layout_.solver_stderr(id)});
  // A solver that failed on a full disk may not have said so (or had no room to).
  if (options_.disk && outcome.state == crater::v1::FAILED && !outcome.to_append.empty() &&
      options_.disk->Low()) {
    outcome.reason += "; " + options_.disk->Describe();
    outcome.to_append.back().mutable_state()->set_reason(outcome.reason);
  }
  for (const auto& event : outcome.to_append) crater::append_event(layout_.events(id), event);
  const auto last = crater::last_event(layout_.events(id));
  const bool result = outcome.state == crater::v1::SUCCEEDED && !run.bed_only;
  // The solver's checksum from its final event (GetJob has shown it since), else the file's.
  const std::string logged =
      last && last->has_state() ? last->state().result_sha256() : std::string();
  store_.MarkFinished(
      id, outcome.state, outcome.reason, last ? last->seq() : 0,
      result ? (logged.empty() ? ResultChecksum(layout_.result_h5(id)) : logged) : "");
  relay_.Notify(id);
}

void Scheduler::End(const std::string& id, JobState state, const std::string& reason) {
  const std::uint64_t seq =
      crater::append_event(layout_.events(id), crater::state_event(state, reason));
  store_.MarkFinished(id, state, reason, seq);
  relay_.Notify(id);
}

LaunchRequest Scheduler::RequestFor(const Job& job) const {
  const std::string& id = job.id();
  return LaunchRequest{id,
                       layout_.dir(id),
                       layout_.spec(id),
                       layout_.events(id),
                       options_.bed_cache,
                       layout_.solver_stdout(id),
                       layout_.solver_stderr(id),
                       job.kind() == crater::v1::BED,
                       job.bed_hash(),
                       job.grains()};
}

}  // namespace craterd
