#include "server/jobs/submission_rate.hpp"

namespace craterd {

bool SubmissionRate::HasRoom(const std::string& user, int per_minute, Clock::time_point now) {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::deque<Clock::time_point>& times = recent_[user];
  while (!times.empty() && now - times.front() >= std::chrono::minutes(1)) times.pop_front();
  return static_cast<int>(times.size()) < per_minute;
}

bool SubmissionRate::Allow(const std::string& user, int per_minute, Clock::time_point now) {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::deque<Clock::time_point>& times = recent_[user];
  while (!times.empty() && now - times.front() >= std::chrono::minutes(1)) times.pop_front();
  if (static_cast<int>(times.size()) >= per_minute) return false;
  times.push_back(now);
  return true;
}

}  // namespace craterd
