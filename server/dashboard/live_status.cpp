#include "server/dashboard/live_status.hpp"

namespace craterd::dashboard {

LiveStatus LiveStatusBoard::Update(const std::string& job_id) {
  std::lock_guard lock(mutex_);
  auto it = followed_.find(job_id);
  if (it == followed_.end()) it = followed_.emplace(job_id, Followed(layout_.events(job_id))).first;
  LiveStatus& status = it->second.status;
  for (auto& event : it->second.reader.read_new()) {
    status.last_seq = event.seq();
    if (event.has_progress()) {
      status.phase = event.progress().phase();
      status.progress = event.progress();
    } else if (event.has_state() && !event.state().phase().empty()) {
      status.phase = event.state().phase();
      status.progress.reset();  // a new solver phase: the old fraction and ETA no longer apply
    }
    if (crater::is_terminal(event)) status.terminal = std::move(event);
  }
  return status;
}

void LiveStatusBoard::Forget(const std::string& job_id) {
  std::lock_guard lock(mutex_);
  followed_.erase(job_id);
}

}  // namespace craterd::dashboard
