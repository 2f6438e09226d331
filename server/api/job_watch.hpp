// WatchJob's source (watch_stream.hpp): the job's event log read by this stream's own reader
// from after_seq on, woken by the event relay when the log grows, with heartbeats while the log
// is quiet; it ends after the terminal event.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "crater/spec/event_log.hpp"
#include "crater/v1/service.pb.h"
#include "server/api/watch_stream.hpp"
#include "server/jobs/event_relay.hpp"
#include "server/store/job_store.hpp"

namespace craterd {

// DATA_LOSS for a log damaged on disk (the events before the damage were sent, in order).
grpc::Status DamagedLog(const std::string& job_id, const crater::EventLogError& error);

class JobWatch final : public WatchSource<crater::v1::WatchJobResponse> {
 public:
  using Step = WatchStep<crater::v1::WatchJobResponse>;

  // job as the caller may see it (its state from the log); log is its events.log.
  JobWatch(const crater::v1::Job& job, std::uint64_t after_seq, JobStore& store, EventRelay& relay,
           const std::filesystem::path& log, std::chrono::milliseconds heartbeat);

  void Attach(std::function<void()> wake) override;
  Step Next() override;

 private:
  Step NextUnguarded();
  // The next event after last_sent_ from the log, one bounded chunk read at a time.
  std::optional<crater::v1::JobEvent> NewEvent();
  Step Heartbeat(TaskPool::Clock::time_point now);

  const std::string job_id_;
  const crater::v1::JobState state_at_start_;
  JobStore& store_;
  EventRelay& relay_;
  const std::chrono::milliseconds heartbeat_;
  const std::shared_ptr<LogSignal> signal_;
  std::shared_ptr<const LogWake> wake_;  // subscribed to signal_ while this source lives
  const EventRelay::Watcher counted_;    // in /metrics' open streams
  crater::EventLogReader reader_;
  std::vector<crater::v1::JobEvent> chunk_;  // read, not sent yet: from chunk_[next_] on
  std::size_t next_ = 0;
  std::uint64_t last_sent_;
  bool ended_;                  // the job has ended: read the log once more, then finish
  bool terminal_sent_ = false;  // finish at the next step
  TaskPool::Clock::time_point next_heartbeat_;
};

}  // namespace craterd
