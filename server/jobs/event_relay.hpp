// Wakes WatchJob streams when a job's event log grows. The relay carries no events itself:
// each watcher reads the log file with its own crater::EventLogReader at its own pace, so a stalled
// watcher holds no buffer and no lock that the solver or other watchers could wait on. A watcher
// either waits on its log's signal (a thread of its own: the dashboard's event streams) or
// subscribes a wake to it (gRPC's WatchJob streams, which hold no thread while they wait).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "server/common/periodic_thread.hpp"

namespace craterd {

// What a subscriber of a LogSignal runs when the log may have changed.
using LogWake = std::function<void()>;

// The change counter of one log; watchers wait for it to move, or subscribe to be woken.
class LogSignal {
 public:
  std::uint64_t generation() const;
  // Waits until the generation differs from seen, the timeout passes or the relay stops;
  // returns the current generation.
  std::uint64_t WaitPast(std::uint64_t seen, std::chrono::milliseconds timeout);
  // Runs *wake after every Bump and at Close, for as long as the subscriber keeps wake: the
  // signal holds it weakly, so dropping it is the unsubscription. wake runs on the thread that
  // bumps (the relay's, or a notifier's), outside the signal's lock; it must only hand the work
  // on, as other subscribers wait for it.
  void Subscribe(const std::shared_ptr<const LogWake>& wake);
  void Bump();
  void Close();  // the relay is shutting down: wake everyone for good
  bool closed() const;

 private:
  // The subscribers still alive; the lock is held. Forgets the others.
  std::vector<std::shared_ptr<const LogWake>> LiveWakes();
  void RunWakes();

  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::uint64_t generation_ = 0;
  bool closed_ = false;
  std::vector<std::weak_ptr<const LogWake>> wakes_;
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
