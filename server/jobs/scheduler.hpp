// Runs queued jobs, up to max_concurrent_jobs launched at a time (running, or submitted to a
// batch queue and waiting there), oldest first within an owner and shared fairly between
// owners (fair_share.hpp); notices when a solver
// ends and settles the job's final state; cancels. On start it re-attaches to the solvers a
// previous daemon left running (a daemon restart does not kill them) and settles those that
// ended meanwhile. On stop it leaves running solvers alone for the next daemon.
//
// Prepared beds are shared (<bed_cache>/<bed hash>.h5, written by the first solver that needs
// it, an impact's or a BED job's): a queued job of either kind whose bed a running job is still
// preparing waits QUEUED until that bed file exists, so that one bed spec is prepared once even
// with max_concurrent_jobs > 1.
#pragma once

#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "server/common/disk_space.hpp"
#include "server/common/periodic_thread.hpp"
#include "server/jobs/event_relay.hpp"
#include "server/jobs/job_layout.hpp"
#include "server/launch/launcher.hpp"
#include "server/store/job_store.hpp"

namespace craterd {

struct SchedulerOptions {
  int max_concurrent_jobs = 1;
  std::chrono::milliseconds cancel_grace{10'000};
  std::chrono::milliseconds poll_interval{200};
  std::filesystem::path bed_cache;
  // Times a job whose solver died while no daemon ran is resumed from its checkpoints before
  // it is failed instead.
  int max_resumes = 3;
  // The data directory's disk (issue 32): no job starts while it is low, and its reserve makes
  // room to record a job's end when the disk is full. Null: not watched.
  DiskSpace* disk = nullptr;
};

enum class CancelOutcome { kCancelled, kStopping, kAlreadyEnded, kNotFound };

class Scheduler {
 public:
  Scheduler(SchedulerOptions options, JobStore& store, Launcher& launcher, EventRelay& relay,
            JobLayout layout);
  ~Scheduler();
  Scheduler(const Scheduler&) = delete;
  Scheduler& operator=(const Scheduler&) = delete;

  void Start();
  void Stop();
  // A job was queued: start it now if there is room.
  void Wake();
  const DiskSpace* disk() const { return options_.disk; }
  // QUEUED and not launched: CANCELLED at once. Launched (running, or waiting in a batch
  // queue): the launcher stops it (SIGTERM to its process group, or scancel), forced after the
  // grace period; CANCELLED when it has ended.
  CancelOutcome Cancel(const std::string& job_id, const std::string& by);

 private:
  struct Running {
    std::unique_ptr<SolverProcess> process;
    std::string cancelled_by;  // non-empty once a cancel was asked for
    std::chrono::steady_clock::time_point kill_at;
    std::string bed_hash;   // the prepared bed it uses or prepares ("" when unknown)
    bool bed_only = false;  // a BED job
    bool started = false;   // RUNNING in the store (false while it waits in a batch queue)
    std::string owner;      // for the fair share between owners
    // Batch-system restarts (requeues) counted as resumes in the store; -1 for an adopted job
    // until its launcher knows the count (those before the adoption were counted already).
    int restarts = 0;
    // The seq of the last solver "resumed from" event in the job's log already accounted for,
    // and whether the next one answers the daemon's own resume (Resume) rather than a requeue.
    std::uint64_t resume_event_seq = 0;
    bool own_resume_unlogged = false;
  };

  void Run();
  void Recover();
  // A RUNNING job whose solver died: relaunched from its newest checkpoint (true), or failed
  // after max_resumes resumes (true), or neither when it has no checkpoint (false).
  bool Resume(const crater::v1::Job& job);
  void ReapEnded();
  void NoteRequeues(const std::string& id, Running& run);
  void StartQueued();
  void StartJob(const crater::v1::Job& job);
  // A running job uses job's bed and that bed is not in the cache yet.
  bool BedBeingPrepared(const crater::v1::Job& job) const;
  void Settle(const std::string& id, const Running& run, const ExitStatus& status);
  void End(const std::string& id, crater::v1::JobState state, const std::string& reason);
  LaunchRequest RequestFor(const crater::v1::Job& job) const;
  Running RunningFor(const crater::v1::Job& job, std::unique_ptr<SolverProcess> process) const;

  SchedulerOptions options_;
  JobStore& store_;
  Launcher& launcher_;
  EventRelay& relay_;
  JobLayout layout_;

  std::mutex mutex_;  // guards running_ and every state transition of a job
  std::map<std::string, Running> running_;
  // Fair share (fair_share.hpp): when each owner last had a job started, as a counter.
  std::map<std::string, std::uint64_t> last_start_;
  std::uint64_t start_counter_ = 0;
  PeriodicThread thread_;  // rounds of Run, every poll_interval
  bool disk_low_ = false;  // said so once
};

}  // namespace craterd
