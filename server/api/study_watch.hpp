// WatchStudy's source (watch_stream.hpp): the study's event log in the study store from after_seq
// on, polled every kPoll (the store has no relay), with heartbeats while it is quiet; it ends
// after the event of the study's end.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <vector>

#include "crater/v1/study.pb.h"
#include "server/api/watch_stream.hpp"
#include "server/store/study_store.hpp"

namespace craterd {

class StudyWatch final : public WatchSource<crater::v1::WatchStudyResponse> {
 public:
  using Step = WatchStep<crater::v1::WatchStudyResponse>;
  static constexpr std::chrono::milliseconds kPoll{250};

  // shutting_down: the service's flag (the watch ends UNAVAILABLE once it is set).
  StudyWatch(const crater::v1::Study& study, std::uint64_t after_seq, StudyStore& studies,
             const std::atomic<bool>& shutting_down, std::chrono::milliseconds heartbeat);

  Step Next() override;

 private:
  Step Heartbeat(TaskPool::Clock::time_point now);

  const std::string study_id_;
  const crater::v1::JobState state_at_start_;
  StudyStore& studies_;
  const std::atomic<bool>& shutting_down_;
  const std::chrono::milliseconds heartbeat_;
  std::vector<crater::v1::StudyEvent> batch_;  // from the last poll, sent up to batch_[next_]
  std::size_t next_ = 0;
  bool poll_ = true;  // ask the store at the next step (the first, and each after a wait)
  std::uint64_t last_sent_;
  bool ended_ = false;  // the study's end was sent or seen: finish at the next step
  TaskPool::Clock::time_point next_heartbeat_;
};

}  // namespace craterd
