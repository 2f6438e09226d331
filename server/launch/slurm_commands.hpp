// Running Slurm's commands (sbatch, squeue, scontrol, scancel) and reading their output. The
// commands run with fork/exec and an argument vector, never through a shell; the parsers are
// pure functions, tested on output captured from Slurm 22.05 (tests/test_slurm_commands.cpp).
#pragma once

#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "server/launch/launcher.hpp"

namespace craterd {

struct CommandResult {
  int exit_code = -1;  // -1: could not start, killed, or timed out
  std::string out;
  std::string err;
  std::string error;  // why exit_code is -1
};

// Runs argv[0] (looked up on PATH) with the daemon's environment plus `environment`; kills it
// after `timeout`. Standard input is /dev/null.
CommandResult RunCommand(const std::vector<std::string>& argv, std::chrono::milliseconds timeout,
                         const std::map<std::string, std::string>& environment = {});

// "sbatch --parsable" prints "<job id>" or "<job id>;<cluster>".
std::optional<std::string> ParseSbatchJobId(const std::string& out);

// One job as squeue shows it with kSqueueFormat.
struct QueueEntry {
  std::string state;  // JOB_STATE: PENDING, RUNNING, COMPLETED, TIMEOUT, ...
  std::string reason;
  int restarts = 0;  // times Slurm started the job again after a requeue
  std::string name;
};

// squeue -O (the -o letters have no restart count): "id|state|reason|restarts|name|", the name
// last, since only it may hold the separator.
inline constexpr const char* kSqueueFormat = "JobID:|,State:|,Reason:|,RestartCnt:|,Name:|";
std::map<std::string, QueueEntry> ParseSqueue(const std::string& out);

// "scontrol -o show job ID": one line of Key=Value fields. Values may hold spaces (Command=
// with its arguments), so a field ends where the next " Key=" begins.
std::map<std::string, std::string> ParseScontrolJob(const std::string& out);

// Where a Slurm job state puts our job.
enum class SlurmPhase { kWaiting, kRunning, kEnded };
SlurmPhase PhaseOf(const std::string& state);

// The end of a Slurm job from its final state, its ExitCode ("code:signal") and its time
// limit ("HH:MM:SS" as scontrol shows it), mapped to ours: COMPLETED/FAILED by the exit code
// (job_outcome decides), TIMEOUT → FAILED "time limit", NODE_FAIL / OUT_OF_MEMORY / BOOT_FAIL /
// DEADLINE / PREEMPTED → FAILED with the reason, CANCELLED → CANCELLED.
ExitStatus EndOf(const std::string& state, const std::string& exit_code,
                 const std::string& time_limit);

}  // namespace craterd
