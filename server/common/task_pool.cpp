#include "server/common/task_pool.hpp"

#include <utility>

namespace craterd {

TaskPool::TaskPool(int threads) {
  for (int i = 0; i < threads; ++i) threads_.emplace_back([this] { Run(); });
}

TaskPool::~TaskPool() { Stop(); }

// A task dropped here is destroyed after the lock is released (it is the parameter): what it
// owns may post again.
void TaskPool::Post(std::function<void()> task) {
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return;
    ready_.push_back(std::move(task));
  }
  changed_.notify_one();
}

void TaskPool::PostAt(Clock::time_point when, std::function<void()> task) {
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return;
    timed_.emplace(when, std::move(task));
  }
  // A waiting thread may be sleeping until a later time than this one.
  changed_.notify_one();
}

void TaskPool::Stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  for (auto& thread : threads_) {
    if (thread.joinable()) thread.join();
  }
  std::deque<std::function<void()>> ready;
  std::multimap<Clock::time_point, std::function<void()>> timed;
  {
    std::lock_guard lock(mutex_);
    ready.swap(ready_);
    timed.swap(timed_);
  }
  // Destroyed here, outside the lock.
}

void TaskPool::Release(Clock::time_point now) {
  while (!timed_.empty() && timed_.begin()->first <= now) {
    ready_.push_back(std::move(timed_.begin()->second));
    timed_.erase(timed_.begin());
  }
}

void TaskPool::Run() {
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    Release(Clock::now());
    if (ready_.empty()) {
      if (timed_.empty()) {
        changed_.wait(lock);
      } else {
        // A copy: while this thread waits, another may run that task and free its node.
        const Clock::time_point next = timed_.begin()->first;
        changed_.wait_until(lock, next);
      }
      continue;
    }
    std::function<void()> task = std::move(ready_.front());
    ready_.pop_front();
    lock.unlock();
    task();
    task = nullptr;  // what it owned goes without the lock
    lock.lock();
  }
}

}  // namespace craterd
