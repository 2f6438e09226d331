// What a solver run says while it runs: its progress lines on stdout and, with an event log
// (crater-solve --events, for craterd), the job's state changes, progress, kinematics, θ slices
// and summary in it (spec/event_log.hpp). Rank 0 speaks for the run; the other ranks' calls do
// nothing, so every rank may call alike.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "crater/impact_run.hpp"
#include "crater/parallel/communicator.hpp"
#include "crater/spec/event_log.hpp"
#include "crater/state/progress.hpp"

namespace crater {

class RunReporter {
 public:
  explicit RunReporter(const Communicator& comm) : comm_(comm) {}

  // From here on rank 0 also appends to the event log at `path`.
  void open_event_log(const std::filesystem::path& path);
  bool has_event_log() const { return events_ != nullptr; }
  // Without the log: a run stopped by a signal leaves its end to whoever sent it.
  void close_event_log() { events_.reset(); }

  void progress(const Progress& p) const;
  void state(v1::JobState state, const std::string& reason = "",
             const std::string& phase = "") const;
  void summary(const RunResult& result) const;
  // The job's SUCCEEDED with its result file's SHA-256 (the impact's end).
  void succeeded_with_result(const std::string& result_sha256) const;

  // The impact's progress, kinematics and θ slices, except those the log already has (`logged`:
  // a resumed run repeats the steps after its checkpoint, event_log.hpp).
  ImpactListener impact_listener(const StreamedSteps& logged = {}) const;

  // A progress callback for a resumed bed preparation: not the (phase, step) events the log at
  // `events` already holds, which the preparation repeats after its checkpoint.
  ProgressCallback progress_after(const std::optional<std::filesystem::path>& events) const;

  const Communicator& comm() const { return comm_; }

 private:
  const Communicator& comm_;
  std::unique_ptr<EventLogWriter> events_;  // rank 0, with an event log
};

}  // namespace crater
