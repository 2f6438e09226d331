// httplib's task queue for the dashboard (issue 32: slow clients). httplib gives each connection
// one thread from its queue for as long as the client takes to send its request; with a fixed
// pool, as many clients sending a header line every few seconds (slowloris) kept everyone else
// waiting. Here a connection gets a thread of its own, started when none is idle, up to
// `max_threads` at once; a thread idle for a minute ends. Beyond max_threads connections wait,
// as before: a reverse proxy with its own request timeouts is the answer to more.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>

#include "server/dashboard/http.hpp"

namespace craterd::dashboard {

class ElasticPool : public httplib::TaskQueue {
 public:
  explicit ElasticPool(std::size_t max_threads) : max_threads_(max_threads) {}
  void enqueue(std::function<void()> task) override;
  void shutdown() override;  // runs what is queued, then waits for every thread to end

 private:
  void Work();

  const std::size_t max_threads_;
  std::mutex mutex_;
  std::condition_variable work_, done_;
  std::deque<std::function<void()>> tasks_;
  std::size_t threads_ = 0, idle_ = 0;
  bool stopping_ = false;
};

}  // namespace craterd::dashboard
