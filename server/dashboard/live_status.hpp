// What a running job's event log says now (last seq, latest progress, a terminal state the
// scheduler has not recorded yet), kept up to date incrementally: each job has one reader that
// only reads what was appended since the previous look, so refreshing the job list every few
// seconds costs a stat and a few bytes per running job, not a re-read of every log.
#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>

#include "crater/spec/event_log.hpp"
#include "crater/v1/events.pb.h"
#include "server/jobs/job_layout.hpp"

namespace craterd::dashboard {

struct LiveStatus {
  std::uint64_t last_seq = 0;
  std::string phase;  // the solver phase ("bed", "impact") or the progress phase within it
  std::optional<crater::v1::Progress> progress;
  std::optional<crater::v1::JobEvent> terminal;  // SUCCEEDED, FAILED or CANCELLED, with its time
};

class LiveStatusBoard {
 public:
  explicit LiveStatusBoard(JobLayout layout) : layout_(std::move(layout)) {}

  // Folds in the events appended to the job's log since the last call.
  LiveStatus Update(const std::string& job_id);
  // The job has ended in the store: its reader is no longer needed.
  void Forget(const std::string& job_id);

 private:
  struct Followed {
    explicit Followed(std::filesystem::path log) : reader(std::move(log)) {}
    crater::EventLogReader reader;
    LiveStatus status;
  };

  JobLayout layout_;
  std::mutex mutex_;
  std::map<std::string, Followed> followed_;
};

}  // namespace craterd::dashboard
