// How a job's solver is started and stopped. The scheduler sees only this interface: the local
// backend (local_launcher.hpp) runs the solver on this machine, the Slurm one
// (slurm_launcher.hpp) submits it to a batch queue.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "crater/v1/events.pb.h"

namespace craterd {

struct LaunchRequest {
  std::string job_id;
  std::filesystem::path job_dir;      // --out
  std::filesystem::path spec;         // --spec
  std::filesystem::path events;       // --events
  std::filesystem::path bed_cache;    // --bed-cache
  std::filesystem::path stdout_path;  // the solver's stdout and stderr go to files, so that a
  std::filesystem::path stderr_path;  // daemon restart never breaks a running solver's pipes
  bool bed_only = false;              // --bed-only: prepare the bed into the cache, no impact
  std::string bed_hash;               // its bed, which may already be in the cache ("" unknown)
  std::int64_t grains = 0;            // its size (an estimate of its run time needs it)
  bool resume = false;                // --resume job_dir: go on from the job's newest checkpoint
};

struct ExitStatus {
  bool known = false;  // false for a solver adopted after a daemon restart (not our child)
  int exit_code = -1;  // when it exited
  int signal = 0;      // when a signal ended it
  // Set when the batch system rather than the solver ended the job: FAILED at a time limit or
  // a node failure, CANCELLED by someone outside craterd; with why.
  crater::v1::JobState ended_by_batch_system = crater::v1::JOB_STATE_UNSPECIFIED;
  std::string batch_reason;
};

// One running solver (the whole MPI job).
class SolverProcess {
 public:
  virtual ~SolverProcess() = default;
  // Id the store keeps to re-attach after a daemon restart: a process group locally,
  // "slurm:<job id>" for Slurm.
  virtual std::string handle() const = 0;
  // False while a batch queue keeps the job waiting for resources (the job stays QUEUED); a
  // local solver starts at once. Never blocks.
  virtual bool Started() = 0;
  // The exit status once it ended; nullopt while it waits or runs. Never blocks.
  virtual std::optional<ExitStatus> Poll() = 0;
  // Times a batch system started the job again after requeueing it (the job resumed from its
  // checkpoint), counted once it runs again; -1 while not known yet. A local solver is never
  // requeued.
  virtual int Restarts() { return 0; }
  // Asks every process of the job to stop with a checkpoint (SIGTERM, or SIGUSR1 through mpirun),
  // or forces it (SIGKILL).
  virtual void Stop(bool force) = 0;
};

class Launcher {
 public:
  virtual ~Launcher() = default;
  // Throws std::runtime_error when the solver cannot be started.
  virtual std::unique_ptr<SolverProcess> Launch(const LaunchRequest& request) = 0;
  // Re-attaches to a solver a previous daemon started; nullptr when it is gone or the handle
  // is not this backend's.
  virtual std::unique_ptr<SolverProcess> Adopt(const LaunchRequest& request,
                                               const std::string& handle) = 0;
};

}  // namespace craterd
