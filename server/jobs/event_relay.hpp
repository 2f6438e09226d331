// Wakes WatchJob streams when a job's event log grows. The relay carries no events itself:
// each watcher reads the log file with its own crater::EventLogReader at its own pace, so a stalled
// watcher holds no buffer and no lock that the solver or other watchers could wait on.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "server/common/periodic_thread.hpp"

namespace craterd {

// The change counter of one log; watchers wait for it to move.
class LogSignal {
 public:
  std::uint64_t generation() const;
  // Waits until the generation differs from seen, the timeout passes or the relay stops;
  // returns the current generation.
  std::uint64_t WaitPast(std::uint64_t seen, std::chrono::milliseconds timeout);
  void Bump();
  void Close();  // the relay is shutting down: wake everyone for good
  bool closed() const;

 private:
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::uint64_t generation_ = 0;
  bool closed_ = false;
};

class EventRelay {
 public:
  explicit EventRelay(std::chrono::milliseconds poll_interval = std::chrono::milliseconds(100));
  ~EventRelay();
  EventRelay(const EventRelay&) = delete;
  EventRelay& operator=(const EventRelay&) = delete;

  // The signal of a job's log, polled for growth while anyone holds it.
  std::shared_ptr<LogSignal> Signal(const std::string& job_id, const std::filesystem::path& log);
  // Wakes the job's watchers now (after the daemon appended an event itself).
  void Notify(const std::string& job_id);
  // Wakes every watcher for good and stops polling.
  void Shutdown();

  // The watchers' counters for /metrics: events sent to them (gRPC WatchJob and the
  // dashboard's event streams) and streams open now (a Watcher each).
  void CountRelayed() { ++relayed_; }
  std::uint64_t relayed() const { return relayed_; }
  std::int64_t watchers() const { return watchers_; }
  class Watcher {
   public:
    explicit Watcher(EventRelay& relay) : relay_(relay) { ++relay_.watchers_; }
    ~Watcher() { --relay_.watchers_; }
    Watcher(const Watcher&) = delete;
    Watcher& operator=(const Watcher&) = delete;

   private:
    EventRelay& relay_;
  };

 private:
  struct Watched {
    std::filesystem::path log;
    std::uintmax_t size = 0;
    std::weak_ptr<LogSignal> signal;
  };

  void PollOnce();

  std::mutex mutex_;  // guards stopping_ and watched_
  bool stopping_ = false;
  std::map<std::string, Watched> watched_;
  PeriodicThread thread_;  // PollOnce every poll interval
  std::atomic<std::uint64_t> relayed_{0};
  std::atomic<std::int64_t> watchers_{0};
};

}  // namespace craterd
