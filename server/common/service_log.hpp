// craterd's structured log and its counters (docs/operations.md, "Logs and metrics"): one JSON
// object per line for every job and study transition, refusal and authentication failure, and
// counters the dashboard port's /metrics serves in Prometheus' text format. One per daemon,
// shared by the job and study stores, the gRPC interceptor and the dashboard; every member is
// safe to call from any thread.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace craterd {

class ServiceLog {
 public:
  // A log line's fields, in order: a name and a value already in JSON (see Quote).
  using Fields = std::vector<std::pair<std::string, std::string>>;

  ServiceLog() = default;
  ~ServiceLog();
  ServiceLog(const ServiceLog&) = delete;
  ServiceLog& operator=(const ServiceLog&) = delete;

  // Appends the lines to `path` from now on ("-": standard error; "": nowhere, counters only).
  // Throws std::runtime_error naming the file when it cannot be opened.
  void Open(const std::string& path);

  // One line {"time": RFC 3339 UTC with ms, "event": event, fields...}, written whole.
  void Write(const std::string& event, const Fields& fields);

  // A job or study changed state (from "" when it was created).
  void JobTransition(const std::string& job_id, const std::string& owner, const std::string& kind,
                     const std::string& from, const std::string& to, const std::string& reason);
  void StudyTransition(const std::string& study_id, const std::string& owner,
                       const std::string& from, const std::string& to, const std::string& reason);
  // A call answered with a status other than OK (UNAUTHENTICATED is logged as "auth_failure");
  // counted by code. CANCELLED from the client side (a watcher that went away) is not a refusal.
  void CallRefused(const std::string& method, const std::string& code, const std::string& message,
                   const std::string& peer);

  // Counters for /metrics (the watchers and events relayed are EventRelay's).
  std::map<std::string, std::uint64_t> refusals_by_code() const;
  std::map<std::string, std::uint64_t> jobs_finished_by_state() const;
  std::uint64_t jobs_submitted() const { return jobs_submitted_; }

  // A JSON string literal of s (quotes, backslashes and control characters escaped).
  static std::string Quote(const std::string& s);

 private:
  mutable std::mutex mutex_;  // the file and the maps
  std::FILE* file_ = nullptr;
  bool owns_file_ = false;
  std::map<std::string, std::uint64_t> refusals_;
  std::map<std::string, std::uint64_t> finished_;
  std::atomic<std::uint64_t> jobs_submitted_{0};
};

}  // namespace craterd
