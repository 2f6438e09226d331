// A daemon thread that runs a round every interval, or sooner when woken, until stopped: the
// scheduler's, the study monitor's and the event relay's. The round runs without the thread's
// own lock, so Wake and Stop never wait for a round; a round that needs its owner's lock takes
// it itself.
#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

namespace craterd {

class PeriodicThread {
 public:
  explicit PeriodicThread(std::chrono::milliseconds interval);
  ~PeriodicThread();  // Stop()
  PeriodicThread(const PeriodicThread&) = delete;
  PeriodicThread& operator=(const PeriodicThread&) = delete;

  // Runs round at once, then again after each interval or Wake, until Stop.
  void Start(std::function<void()> round);
  // Ends the thread and joins it (a round under way finishes first); again is a no-op.
  void Stop();
  // The next round starts without waiting out the interval.
  void Wake();

 private:
  void Run(const std::function<void()>& round);

  std::chrono::milliseconds interval_;
  std::mutex mutex_;  // guards stopping_ and woken_
  std::condition_variable wake_;
  bool stopping_ = false;
  bool woken_ = false;
  std::thread thread_;
};

}  // namespace craterd
