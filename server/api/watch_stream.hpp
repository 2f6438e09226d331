// A server-streaming watch (WatchJob, WatchStudy) on gRPC's callback API: no thread waits for a
// watcher. Whenever something may have changed (a write finished, the job's log grew, the call
// was cancelled, the stream's timer came) the stream takes a step on the daemon's TaskPool: it
// asks its WatchSource what comes next and starts one write, waits, or finishes. One message at
// a time is in flight, so a stalled watcher holds one message and its source's read-ahead (one
// chunk of the log), as a thread blocked in a synchronous Write did.
//
// Lifetime. gRPC calls the reactor until its OnDone, which comes after Finish and after the last
// OnWriteDone; the reactor deletes itself there, and nothing refers to it afterwards. What the
// pool's tasks, the timers and the relay's wakes reach is the WatchStream: held by shared_ptr by
// the reactor and by each queued step, by weak_ptr by timers and wakes. Only a step calls
// StartWrite and Finish, steps run one at a time, and a step touches the reactor no more once it
// has called Finish; so a late wake finds a finished stream and does nothing.
#pragma once

#include <grpcpp/support/server_callback.h>
#include <grpcpp/support/status.h>

#include <functional>
#include <memory>
#include <mutex>
#include <utility>

#include "server/api/guarded.hpp"
#include "server/common/task_pool.hpp"

namespace craterd {

// How a watch ends when its client went away (a write failed or the call was cancelled), and
// when the daemon stops.
inline grpc::Status WatcherGone() {
  return grpc::Status(grpc::StatusCode::CANCELLED, "the watcher went away");
}
inline grpc::Status ShuttingDown() {
  return grpc::Status(grpc::StatusCode::UNAVAILABLE,
                      "craterd is shutting down; resume with after_seq");
}

// What a watch does next.
template <class Response>
struct WatchStep {
  using Time = TaskPool::Clock::time_point;
  enum class Kind { kSend, kWait, kFinish };

  static WatchStep Send(Response response) {
    WatchStep step;
    step.kind = Kind::kSend;
    step.response = std::move(response);
    return step;
  }
  // Until woken, and by `by` at the latest (Time::max(): only when woken).
  static WatchStep Wait(Time by) {
    WatchStep step;
    step.wake_by = by;
    return step;
  }
  static WatchStep Finish(grpc::Status status) {
    WatchStep step;
    step.kind = Kind::kFinish;
    step.status = std::move(status);
    return step;
  }

  Kind kind = Kind::kWait;
  Response response;
  grpc::Status status;
  Time wake_by = Time::max();
};

// What a watch sends. The stream calls Next on the pool, one call at a time, never while a write
// is in flight and never after a kFinish; it may read files and stores, briefly. An exception
// ends the call INTERNAL, as Guarded does for the other RPCs.
template <class Response>
class WatchSource {
 public:
  virtual ~WatchSource() = default;
  // Once, before the first Next: wake makes the stream step again soon. It may be called from
  // any thread for as long as the source lives, and does nothing once the stream has ended.
  virtual void Attach(std::function<void()> wake) { (void)wake; }
  virtual WatchStep<Response> Next() = 0;
};

// A watch refused before its first message (UNAUTHENTICATED, NOT_FOUND, OUT_OF_RANGE, ...).
template <class Response>
grpc::ServerWriteReactor<Response>* RefusedWatch(grpc::Status status) {
  class Refused final : public grpc::ServerWriteReactor<Response> {
   public:
    explicit Refused(grpc::Status s) { this->Finish(std::move(s)); }
    void OnDone() override { delete this; }
  };
  return new Refused(std::move(status));
}

template <class Response>
class WatchStream : public std::enable_shared_from_this<WatchStream<Response>> {
 public:
  // The reactor the service's method returns. Its first step, on the pool, sends what is there
  // already (gRPC holds a write started before the method returns until the call is bound).
  static grpc::ServerWriteReactor<Response>* Start(TaskPool& pool,
                                                   std::unique_ptr<WatchSource<Response>> source) {
    std::shared_ptr<WatchStream> stream(new WatchStream(pool, std::move(source)));
    auto* reactor = new Reactor(stream);
    stream->reactor_ = reactor;
    stream->source_->Attach([weak = std::weak_ptr<WatchStream>(stream)] {
      if (auto s = weak.lock()) s->Wake();
    });
    stream->Wake();
    return reactor;
  }

 private:
  using Time = TaskPool::Clock::time_point;

  class Reactor final : public grpc::ServerWriteReactor<Response> {
   public:
    explicit Reactor(std::shared_ptr<WatchStream> stream) : stream_(std::move(stream)) {}
    void OnWriteDone(bool ok) override { stream_->WriteDone(ok); }
    void OnCancel() override { stream_->Cancelled(); }
    // gRPC's last call on this reactor: the stream (and its source) may outlive it for a
    // moment, in a task that will find it finished.
    void OnDone() override { delete this; }

   private:
    std::shared_ptr<WatchStream> stream_;
  };

  WatchStream(TaskPool& pool, std::unique_ptr<WatchSource<Response>> source)
      : pool_(pool), source_(std::move(source)) {}

  // From any thread: a step soon. A stream woken while a step is queued or under way steps
  // once more after it, so no wake is lost and no two steps overlap.
  void Wake() {
    {
      std::lock_guard lock(mutex_);
      if (busy_) {
        again_ = true;
        return;
      }
      busy_ = true;
    }
    pool_.Post([self = this->shared_from_this()] { self->Steps(); });
  }

  void Steps() {
    for (;;) {
      Step();
      std::lock_guard lock(mutex_);
      if (!again_) {
        busy_ = false;
        return;
      }
      again_ = false;
    }
  }

  void Step() {
    if (finished_) return;
    bool gone = false;
    {
      std::lock_guard lock(mutex_);
      if (writing_) return;  // its OnWriteDone wakes the stream
      gone = gone_;
    }
    WatchStep<Response> next = WatchStep<Response>::Finish(WatcherGone());
    if (!gone) {
      const grpc::Status thrown = Guarded([&] {
        next = source_->Next();
        return grpc::Status::OK;
      });
      if (!thrown.ok()) next = WatchStep<Response>::Finish(thrown);
    }
    switch (next.kind) {
      case WatchStep<Response>::Kind::kSend:
        out_ = std::move(next.response);
        {
          std::lock_guard lock(mutex_);
          writing_ = true;
        }
        reactor_->StartWrite(&out_);
        return;
      case WatchStep<Response>::Kind::kFinish:
        finished_ = true;
        reactor_->Finish(std::move(next.status));  // the stream's last touch of the reactor
        return;
      case WatchStep<Response>::Kind::kWait:
        ArmTimer(next.wake_by);
        return;
    }
  }

  // One timer at a time is enough: one that fires before the stream's time has come only makes
  // it step, find nothing due, and arm the next.
  void ArmTimer(Time when) {
    if (when == Time::max()) return;
    {
      std::lock_guard lock(mutex_);
      if (when >= timer_at_) return;
      timer_at_ = when;
    }
    pool_.PostAt(when, [weak = this->weak_from_this(), when] {
      if (auto self = weak.lock()) self->TimerFired(when);
    });
  }

  void TimerFired(Time when) {
    {
      std::lock_guard lock(mutex_);
      if (timer_at_ == when) timer_at_ = Time::max();
    }
    Wake();
  }

  // No step touches out_ while a write is in flight, and gRPC is done with it now: an idle
  // watcher keeps no copy of the last (maybe large) message.
  void WriteDone(bool ok) {
    out_ = Response();
    {
      std::lock_guard lock(mutex_);
      writing_ = false;
      if (!ok) gone_ = true;
    }
    Wake();
  }

  void Cancelled() {
    {
      std::lock_guard lock(mutex_);
      gone_ = true;
    }
    Wake();
  }

  TaskPool& pool_;
  // Touched by steps only (one at a time, each after the last under mutex_), and out_ by the end
  // of the write that sends it.
  std::unique_ptr<WatchSource<Response>> source_;
  grpc::ServerWriteReactor<Response>* reactor_ = nullptr;  // until the step that finishes
  Response out_;                                           // the write in flight
  bool finished_ = false;

  std::mutex mutex_;    // guards the rest
  bool busy_ = false;   // a step is queued or under way
  bool again_ = false;  // woken while busy: step once more
  bool writing_ = false;
  bool gone_ = false;  // the call was cancelled or a write failed: finish CANCELLED
  Time timer_at_ = Time::max();
};

}  // namespace craterd
