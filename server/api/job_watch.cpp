#include "server/api/job_watch.hpp"

#include <google/protobuf/util/time_util.h>

#include "server/common/job_state.hpp"

namespace craterd {

using crater::v1::WatchJobResponse;
using grpc::Status;

Status DamagedLog(const std::string& job_id, const crater::EventLogError& error) {
  return Status(grpc::StatusCode::DATA_LOSS,
                "events.log of job " + job_id + " is damaged: " + error.what());
}

JobWatch::JobWatch(const crater::v1::Job& job, std::uint64_t after_seq, JobStore& store,
                   EventRelay& relay, const std::filesystem::path& log,
                   std::chrono::milliseconds heartbeat)
    : job_id_(job.id()),
      state_at_start_(job.state()),
      store_(store),
      relay_(relay),
      heartbeat_(heartbeat),
      signal_(relay.Signal(job.id(), log)),
      counted_(relay),
      reader_(log),
      last_sent_(after_seq),
      ended_(Ended(job.state())),
      next_heartbeat_(TaskPool::Clock::now() + heartbeat) {}

void JobWatch::Attach(std::function<void()> wake) {
  wake_ = std::make_shared<const LogWake>(std::move(wake));
  signal_->Subscribe(wake_);
}

JobWatch::Step JobWatch::Next() {
  try {
    return NextUnguarded();
  } catch (const crater::EventLogError& e) {
    return Step::Finish(DamagedLog(job_id_, e));
  }
}

// The synchronous loop this replaces, one step at a time: what is new in the log, then the end
// of an ended job, the daemon's shutdown, a heartbeat when due, or a wait for the relay.
JobWatch::Step JobWatch::NextUnguarded() {
  if (terminal_sent_) return Step::Finish(Status::OK);
  if (auto event = NewEvent()) {
    last_sent_ = event->seq();
    terminal_sent_ = crater::is_terminal(*event);
    WatchJobResponse response;
    *response.mutable_event() = std::move(*event);
    relay_.CountRelayed();
    next_heartbeat_ = TaskPool::Clock::now() + heartbeat_;
    return Step::Send(std::move(response));
  }
  // A job that had ended before the call (or since a heartbeat) with nothing newer to send.
  if (ended_) return Step::Finish(Status::OK);
  if (signal_->closed()) return Step::Finish(ShuttingDown());
  const auto now = TaskPool::Clock::now();
  if (now >= next_heartbeat_) return Heartbeat(now);
  return Step::Wait(next_heartbeat_);
}

std::optional<crater::v1::JobEvent> JobWatch::NewEvent() {
  for (;;) {
    while (next_ < chunk_.size()) {
      crater::v1::JobEvent& event = chunk_[next_++];
      if (event.seq() > last_sent_) return std::move(event);
    }
    chunk_ = reader_.read_new();  // an idle stream keeps no spent chunk
    next_ = 0;
    if (chunk_.empty()) return std::nullopt;
  }
}

JobWatch::Step JobWatch::Heartbeat(TaskPool::Clock::time_point now) {
  const auto current = store_.Get(job_id_);
  const crater::v1::JobState state = current ? current->state() : state_at_start_;
  WatchJobResponse response;
  auto* beat = response.mutable_heartbeat();
  *beat->mutable_time() = google::protobuf::util::TimeUtil::GetCurrentTime();
  beat->set_last_seq(last_sent_);
  beat->set_state(state);
  next_heartbeat_ = now + heartbeat_;
  ended_ = Ended(state);  // read the log once more, then stop
  return Step::Send(std::move(response));
}

}  // namespace craterd
