#include "server/dashboard/event_json_cache.hpp"

#include "server/dashboard/views.hpp"

namespace craterd::dashboard {

std::shared_ptr<const std::string> EventJsonCache::Json(const std::string& job_id,
                                                        const crater::v1::JobEvent& event) {
  Key key{job_id, event.seq()};
  {
    std::lock_guard lock(mutex_);
    if (const auto it = entries_.find(key); it != entries_.end()) return it->second;
  }
  // Printed outside the lock, so streams of other jobs never wait on it; two streams that
  // print the same event at once keep the first copy.
  auto json = std::make_shared<const std::string>(EventJson(event));
  std::lock_guard lock(mutex_);
  const auto [it, inserted] = entries_.emplace(key, json);
  if (!inserted) return it->second;
  order_.push_back(std::move(key));
  bytes_ += json->size();
  while (bytes_ > max_bytes_ && order_.size() > 1) {
    const auto oldest = entries_.find(order_.front());
    bytes_ -= oldest->second->size();
    entries_.erase(oldest);
    order_.pop_front();
  }
  return json;
}

}  // namespace craterd::dashboard
