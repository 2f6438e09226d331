// A few daemon threads that run posted tasks, at once or at a given time: the work of every open
// watch stream (WatchJob, WatchStudy) runs here, so a thousand streams need these threads and
// no more. A task must be short and must not throw; one that waits for something posts itself
// again instead of blocking a thread the other streams need.
#pragma once

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

namespace craterd {

class TaskPool {
 public:
  using Clock = std::chrono::steady_clock;

  explicit TaskPool(int threads);
  ~TaskPool();  // Stop()
  TaskPool(const TaskPool&) = delete;
  TaskPool& operator=(const TaskPool&) = delete;

  // Runs task on one of the threads, in the order posted.
  void Post(std::function<void()> task);
  // Runs task once `when` has come (then as Post does).
  void PostAt(Clock::time_point when, std::function<void()> task);
  // Runs no more tasks: lets the ones under way finish, joins the threads and drops the ones
  // still waiting (after that, Post and PostAt drop theirs). Again is a no-op; never from a
  // task of the pool (it would join its own thread).
  void Stop();

 private:
  void Run();
  // Moves the timed tasks whose time has come to ready_; the lock is held.
  void Release(Clock::time_point now);

  std::mutex mutex_;  // guards everything below but threads_
  std::condition_variable changed_;
  bool stopping_ = false;
  std::deque<std::function<void()>> ready_;
  std::multimap<Clock::time_point, std::function<void()>> timed_;
  std::vector<std::thread> threads_;
};

}  // namespace craterd
