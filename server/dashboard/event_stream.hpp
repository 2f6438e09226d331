// A job's event log as Server-Sent Events, "id:" = seq: a browser that reconnects sends
// Last-Event-ID and resumes after it without a gap or a duplicate, as WatchJob does with
// after_seq. One log, one relay: each stream reads the log with its own crater::EventLogReader
// and sleeps on the gRPC side's EventRelay signal, so a slow browser holds no buffer and no
// lock the solver or other watchers could wait on (the file is the buffer). The events' JSON is
// printed once per job for all its streams (EventJsonCache).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>

#include "crater/v1/service.pb.h"
#include "server/dashboard/event_json_cache.hpp"
#include "server/dashboard/http.hpp"
#include "server/jobs/event_relay.hpp"
#include "server/jobs/job_layout.hpp"

namespace craterd::dashboard {

struct EventStreamOptions {
  int max_streams = 32;                        // open at once; more get 503
  int events_per_stream = 0;                   // end a response after this many events (0: never)
  std::chrono::milliseconds heartbeat{10000};  // an SSE comment when the log is quiet
};

class EventStreams {
 public:
  EventStreams(EventRelay& relay, JobLayout layout, EventStreamOptions options)
      : relay_(relay), layout_(std::move(layout)), options_(options) {}

  // Streams the job's events after after_seq into res. A job that has ended with nothing
  // newer gets 204, which tells EventSource not to reconnect. job_ended re-reads the store
  // (at heartbeats) for a job that ended without a terminal event in its log.
  void Serve(const crater::v1::Job& job, std::uint64_t after_seq, std::function<bool()> job_ended,
             httplib::Response& res);
  // Ends every open stream (daemon shutdown); browsers reconnect to the next daemon.
  void Shutdown() { stopping_ = true; }
  int open() const { return open_; }

 private:
  EventRelay& relay_;
  JobLayout layout_;
  EventStreamOptions options_;
  EventJsonCache json_;
  std::atomic<int> open_{0};
  std::atomic<bool> stopping_{false};
};

}  // namespace craterd::dashboard
