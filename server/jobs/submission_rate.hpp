// Per-user limit on how many submissions a user may make per minute, so that one client in a
// loop cannot flood a shared service. A sliding window of the last minute's submissions per
// user; thread-safe (gRPC calls arrive on many threads). The service keeps two: accepted
// submissions, and refused ones (with a higher limit), so typos do not lock a user out.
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
  // Whether one more would be within `per_minute`, without counting it.
  bool HasRoom(const std::string& user, int per_minute, Clock::time_point now = Clock::now());

 private:
  std::mutex mutex_;
  std::map<std::string, std::deque<Clock::time_point>> recent_;
};

}  // namespace craterd
