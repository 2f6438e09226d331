#include "server/dashboard/elastic_pool.hpp"

#include <thread>

namespace craterd::dashboard {

void ElasticPool::enqueue(std::function<void()> task) {
  std::lock_guard lock(mutex_);
  tasks_.push_back(std::move(task));
  if (tasks_.size() > idle_ && threads_ < max_threads_) {
    ++threads_;
    std::thread([this] { Work(); }).detach();
  } else {
    work_.notify_one();
  }
}

void ElasticPool::shutdown() {
  std::unique_lock lock(mutex_);
  stopping_ = true;
  work_.notify_all();
  done_.wait(lock, [this] { return threads_ == 0; });
}

void ElasticPool::Work() {
  std::unique_lock lock(mutex_);
  for (;;) {
    ++idle_;
    work_.wait_for(lock, std::chrono::minutes(1), [this] { return stopping_ || !tasks_.empty(); });
    --idle_;
    if (tasks_.empty()) break;  // stopping, or idle for a minute
    auto task = std::move(tasks_.front());
    tasks_.pop_front();
    lock.unlock();
    task();
    lock.lock();
  }
  if (--threads_ == 0) done_.notify_all();
}

}  // namespace craterd::dashboard
