// How a job ended, decided after its solver exited: the solver's own terminal event when it
// wrote one; otherwise CANCELLED when a cancel was asked for; the batch system's verdict when
// it ended the job (a time limit, a node failure, an scancel outside craterd); SUCCEEDED when
// it exited 0 and left a summary (for a bed preparation: the bed's sidecar; solvers without an
// event log), or FAILED with the exit code and the last words on its stderr.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "crater/v1/events.pb.h"
#include "server/launch/launcher.hpp"

namespace craterd {

struct Outcome {
  crater::v1::JobState state = crater::v1::FAILED;
  std::string reason;
  // Events the daemon appends to the log (none when the solver's terminal event is there).
  std::vector<crater::v1::JobEvent> to_append;
};

struct EndedRun {
  ExitStatus status;
  std::string cancelled_by;  // "" when nobody cancelled
  std::filesystem::path events;
  std::filesystem::path summary_json;
  std::filesystem::path bed_json;  // BED jobs: the prepared bed's sidecar; "" for impacts
  std::filesystem::path stderr_path;
};

Outcome DecideOutcome(const EndedRun& run);

// The solver's own last "crater-solve: ..." line of a stderr file ("" when it wrote none).
std::string OwnMessage(const std::filesystem::path& path);
// The solver's explanation in its stderr: its last "crater-solve: ..." line, else the last
// non-empty lines, at most max_chars.
std::string StderrTail(const std::filesystem::path& path, std::size_t max_chars = 600);

}  // namespace craterd
