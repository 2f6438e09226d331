#include "server/common/periodic_thread.hpp"

#include <utility>

namespace craterd {

PeriodicThread::PeriodicThread(std::chrono::milliseconds interval) : interval_(interval) {}

PeriodicThread::~PeriodicThread() { Stop(); }

void PeriodicThread::Start(std::function<void()> round) {
  thread_ = std::thread([this, round = std::move(round)] { Run(round); });
}

void PeriodicThread::Stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void PeriodicThread::Wake() {
  {
    std::lock_guard lock(mutex_);
    woken_ = true;
  }
  wake_.notify_all();
}

void PeriodicThread::Run(const std::function<void()>& round) {
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    lock.unlock();
    round();
    lock.lock();
    wake_.wait_for(lock, interval_, [&] { return stopping_ || woken_; });
    woken_ = false;
  }
}

}  // namespace craterd
