#include "server/api/study_watch.hpp"

#include <google/protobuf/util/time_util.h>

#include <algorithm>

#include "server/common/job_state.hpp"

namespace craterd {

using crater::v1::WatchStudyResponse;

StudyWatch::StudyWatch(const crater::v1::Study& study, std::uint64_t after_seq, StudyStore& studies,
                       const std::atomic<bool>& shutting_down, std::chrono::milliseconds heartbeat)
    : study_id_(study.id()),
      state_at_start_(study.state()),
      studies_(studies),
      shutting_down_(shutting_down),
      heartbeat_(heartbeat),
      last_sent_(after_seq),
      next_heartbeat_(TaskPool::Clock::now() + heartbeat) {}

// The synchronous loop this replaces, one step at a time: the events of the last poll, then the
// daemon's shutdown, a heartbeat when due, or a wait until the next poll.
StudyWatch::Step StudyWatch::Next() {
  if (ended_) return Step::Finish(grpc::Status::OK);
  if (poll_) {
    batch_ = studies_.EventsAfter(study_id_, last_sent_);
    next_ = 0;
    poll_ = false;
  }
  if (next_ < batch_.size()) {
    const crater::v1::StudyEvent& event = batch_[next_++];
    WatchStudyResponse response;
    *response.mutable_event() = event;
    last_sent_ = event.seq();
    next_heartbeat_ = TaskPool::Clock::now() + heartbeat_;
    ended_ = event.has_state() && Ended(event.state().state());
    return Step::Send(std::move(response));
  }
  if (shutting_down_) return Step::Finish(ShuttingDown());
  const auto now = TaskPool::Clock::now();
  if (now >= next_heartbeat_) return Heartbeat(now);
  poll_ = true;
  return Step::Wait(std::min(now + kPoll, next_heartbeat_));
}

StudyWatch::Step StudyWatch::Heartbeat(TaskPool::Clock::time_point now) {
  const auto current = studies_.Get(study_id_);
  WatchStudyResponse beat;
  *beat.mutable_heartbeat()->mutable_time() = google::protobuf::util::TimeUtil::GetCurrentTime();
  beat.mutable_heartbeat()->set_last_seq(last_sent_);
  beat.mutable_heartbeat()->set_state(current ? current->state() : state_at_start_);
  next_heartbeat_ = now + heartbeat_;
  // A study that had ended before this call, with nothing newer than after_seq.
  ended_ =
      current && Ended(current->state()) && studies_.EventsAfter(study_id_, last_sent_).empty();
  return Step::Send(std::move(beat));
}

}  // namespace craterd
