// The JSON of recent events, shared by every event stream of a job: N browsers watching one job
// print each event once, not N times. Printing protobuf's JSON is most of what a stream costs
// (the benchmark deploy/bench/dashboard_watchers.py measured 20 streams of a tiny job at
// 1.4 s of craterd CPU per 11 s impact without this cache), and that CPU is taken from the
// cores the solver runs on. Bounded in bytes, oldest out first.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include "crater/v1/events.pb.h"

namespace craterd::dashboard {

class EventJsonCache {
 public:
  explicit EventJsonCache(std::size_t max_bytes = std::size_t{16} << 20) : max_bytes_(max_bytes) {}

  // The event's JSON (EventJson), printed once per job and seq while it stays cached.
  std::shared_ptr<const std::string> Json(const std::string& job_id,
                                          const crater::v1::JobEvent& event);

 private:
  using Key = std::pair<std::string, std::uint64_t>;  // job id, seq: a log never rewrites a seq

  std::size_t max_bytes_;
  std::mutex mutex_;
  std::map<Key, std::shared_ptr<const std::string>> entries_;
  std::deque<Key> order_;  // oldest first
  std::size_t bytes_ = 0;
};

}  // namespace craterd::dashboard
