// How a job's solver is started and stopped. The scheduler sees only this interface, so a
// batch-scheduler backend (Slurm: sbatch/scancel/squeue) can replace the local one.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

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
};

struct ExitStatus {
  bool known = false;  // false for a solver adopted after a daemon restart (not our child)
  int exit_code = -1;  // when it exited
  int signal = 0;      // when a signal ended it
};

// One running solver (the whole MPI job).
class SolverProcess {
 public:
  virtual ~SolverProcess() = default;
  // Id the store keeps to re-attach after a daemon restart (a process group locally).
  virtual int handle() const = 0;
  // The exit status once it ended; nullopt while it runs. Never blocks.
  virtual std::optional<ExitStatus> Poll() = 0;
  // Asks every process of the job to stop (SIGTERM), or forces it (SIGKILL).
  virtual void Stop(bool force) = 0;
};

class Launcher {
 public:
  virtual ~Launcher() = default;
  // Throws std::runtime_error when the solver cannot be started.
  virtual std::unique_ptr<SolverProcess> Launch(const LaunchRequest& request) = 0;
  // Re-attaches to a solver a previous daemon started; nullptr when it is gone.
  virtual std::unique_ptr<SolverProcess> Adopt(const LaunchRequest& request, int handle) = 0;
};

}  // namespace craterd
