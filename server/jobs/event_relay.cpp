#include "server/jobs/event_relay.hpp"

#include <system_error>
#include <vector>

namespace craterd {
namespace {

std::uintmax_t SizeOf(const std::filesystem::path& path) {
  std::error_code error;
  const auto size = std::filesystem::file_size(path, error);
  return error ? 0 : size;
}

}  // namespace

std::uint64_t LogSignal::generation() const {
  std::lock_guard lock(mutex_);
  return generation_;
}

std::uint64_t LogSignal::WaitPast(std::uint64_t seen, std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, timeout, [&] { return generation_ != seen || closed_; });
  return generation_;
}

void LogSignal::Subscribe(const std::shared_ptr<const LogWake>& wake) {
  std::lock_guard lock(mutex_);
  // Pruned here too, so that watchers coming and going on a quiet log leave nothing behind.
  std::erase_if(wakes_, [](const auto& w) { return w.expired(); });
  wakes_.push_back(wake);
}

std::vector<std::shared_ptr<const LogWake>> LogSignal::LiveWakes() {
  std::vector<std::shared_ptr<const LogWake>> live;
  live.reserve(wakes_.size());
  for (const auto& w : wakes_) {
    if (auto wake = w.lock()) live.push_back(std::move(wake));
  }
  wakes_.assign(live.begin(), live.end());
  return live;
}

// Outside the lock, so that the wakes may take their streams' locks and WaitPast's waiters do not
// wait for a thousand wakes. `live` keeps each wake alive while it runs, even when it ends the
// last reference to its subscriber.
void LogSignal::RunWakes() {
  std::vector<std::shared_ptr<const LogWake>> live;
  {
    std::lock_guard lock(mutex_);
    live = LiveWakes();
  }
  for (const auto& wake : live) (*wake)();
}

void LogSignal::Bump() {
  {
    std::lock_guard lock(mutex_);
    ++generation_;
  }
  changed_.notify_all();
  RunWakes();
}

void LogSignal::Close() {
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
  }
  changed_.notify_all();
  RunWakes();
}

bool LogSignal::closed() const {
  std::lock_guard lock(mutex_);
  return closed_;
}

EventRelay::EventRelay(std::chrono::milliseconds poll_interval) : thread_(poll_interval) {
  thread_.Start([this] { PollOnce(); });
}

EventRelay::~EventRelay() { Shutdown(); }

std::shared_ptr<LogSignal> EventRelay::Signal(const std::string& job_id,
                                              const std::filesystem::path& log) {
  std::lock_guard lock(mutex_);
  Watched& w = watched_[job_id];
  auto signal = w.signal.lock();
  if (!signal) {
    signal = std::make_shared<LogSignal>();
    if (stopping_) signal->Close();
    w = Watched{log, SizeOf(log), signal};
  }
  return signal;
}

void EventRelay::Notify(const std::string& job_id) {
  std::shared_ptr<LogSignal> signal;
  {
    std::lock_guard lock(mutex_);
    const auto it = watched_.find(job_id);
    if (it != watched_.end()) signal = it->second.signal.lock();
  }
  if (signal) signal->Bump();
}

void EventRelay::Shutdown() {
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return;
    stopping_ = true;
    for (auto& [id, w] : watched_) {
      if (auto s = w.signal.lock()) s->Close();
    }
  }
  thread_.Stop();
}

// A stat() per watched log per interval: cheap, and it works for logs on NFS, where inotify
// would miss the writes of a solver on another node.
void EventRelay::PollOnce() {
  std::vector<std::pair<std::string, std::filesystem::path>> logs;
  {
    std::lock_guard lock(mutex_);
    for (auto it = watched_.begin(); it != watched_.end();) {
      if (it->second.signal.expired()) {
        it = watched_.erase(it);
      } else {
        logs.emplace_back(it->first, it->second.log);
        ++it;
      }
    }
  }
  for (const auto& [id, log] : logs) {
    const auto size = SizeOf(log);  // outside the lock: stat may be slow on network storage
    std::shared_ptr<LogSignal> signal;
    {
      std::lock_guard lock(mutex_);
      const auto it = watched_.find(id);
      if (it == watched_.end() || it->second.size == size) continue;
      it->second.size = size;
      signal = it->second.signal.lock();
    }
    if (signal) signal->Bump();
  }
}

}  // namespace craterd
