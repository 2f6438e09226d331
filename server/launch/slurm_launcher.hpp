// Runs crater-solve through Slurm: each job becomes an sbatch script that runs
// "srun <srun_options> crater-solve ..." in the job's directory, which the compute nodes must
// share with this head node; the event log and the result files come back through it.
//
// One background thread watches every job with one squeue per poll interval, so that Poll and
// Started only read its cache. A job's final state is recorded the first time squeue shows
// it (Slurm forgets ended jobs after MinJobAge); a job that has already vanished (ended while
// no daemon watched) is asked for once more with scontrol, and then read from the exit_code
// file the batch script writes into the job's directory at its end.
#pragma once

#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "server/launch/job_cost.hpp"
#include "server/launch/launcher.hpp"

namespace craterd {

struct SlurmLauncherOptions {
  std::string solver_path;
  int ranks = 1;
  std::string partition;  // "" = the cluster's default
  std::string account;
  std::vector<std::string> sbatch_options;
  std::vector<std::string> srun_options{"--mpi=pmix"};
  TimeLimitPolicy time_limit;
  std::map<std::string, std::string> environment;  // for sbatch, which passes it to the job
  std::string bin_dir;                             // of sbatch & co; "" = on PATH
  std::chrono::milliseconds poll_interval{1000};
  std::chrono::milliseconds command_timeout{30'000};
  // A requeued job (preempted, scontrol requeue, or requeued by its script at a time-limit
  // warning) resumes from its checkpoint at most this many times.
  int max_resumes = 3;
  int warning_seconds = 300;  // SIGTERM to the solver this long before the time limit
};

// A job's files in its directory besides the solver's own.
inline constexpr const char* kBatchScript = "slurm-job.sh";
inline constexpr const char* kExitCodeFile = "exit_code";

class SlurmQueue;

class SlurmLauncher : public Launcher {
 public:
  explicit SlurmLauncher(SlurmLauncherOptions options);
  ~SlurmLauncher() override;
  SlurmLauncher(const SlurmLauncher&) = delete;
  SlurmLauncher& operator=(const SlurmLauncher&) = delete;

  // Submits with sbatch; throws std::runtime_error with sbatch's message when it refuses.
  std::unique_ptr<SolverProcess> Launch(const LaunchRequest& request) override;
  // Handles are "slurm:<job id>".
  std::unique_ptr<SolverProcess> Adopt(const LaunchRequest& request,
                                       const std::string& handle) override;

  // The sbatch arguments of a job (tested; Launch runs them).
  std::vector<std::string> SbatchArguments(const LaunchRequest& request,
                                           int time_limit_minutes) const;

 private:
  std::string Tool(const std::string& name) const;
  int WarningSeconds(int time_limit_minutes) const;

  SlurmLauncherOptions options_;
  std::shared_ptr<SlurmQueue> queue_;
};

}  // namespace craterd
