// Per-user limit on how many jobs (impacts and beds) a user may submit per minute, so that one
// client in a loop cannot flood a shared service. A sliding window of the last minute's
// submissions per user; thread-safe (gRPC calls arrive on many threads).
#pragma once

#include <chrono>
#include <deque>
#include <map>
#include <mutex>
#include <string>

namespace craterd {

class SubmissionRate {
 public:
  using Clock = std::chrono::steady_clock;

  // Counts one submission of `user` and returns true if it is within `per_minute`.
  bool Allow(const std::string& user, int per_minute, Clock::time_point now = Clock::now());

 private:
  std::mutex mutex_;
  std::map<std::string, std::deque<Clock::time_point>> recent_;
};

}  // namespace craterd
