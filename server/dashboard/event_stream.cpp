#include "server/dashboard/event_stream.hpp"

#include <memory>
#include <string>
#include <vector>

#include "crater/spec/event_log.hpp"
#include "server/common/job_state.hpp"
#include "server/dashboard/views.hpp"

namespace craterd::dashboard {
namespace {

using Clock = std::chrono::steady_clock;
// How often a quiet stream checks for shutdown and a vanished browser.
constexpr std::chrono::milliseconds kSlice{250};

// One open stream: its own reader and position in the log; counted as a watcher while it lives.
struct Stream {
  Stream(EventRelay& r, std::string id, std::shared_ptr<LogSignal> s,
         const std::filesystem::path& log, std::uint64_t after)
      : relay(r),
        counted(r),
        job_id(std::move(id)),
        signal(std::move(s)),
        reader(log),
        last_sent(after) {}
  EventRelay& relay;
  EventRelay::Watcher counted;
  std::string job_id;
  std::shared_ptr<LogSignal> signal;
  crater::EventLogReader reader;
  std::uint64_t last_sent;
  int sent = 0;
  bool ended = false;
  Clock::time_point next_heartbeat;
};

bool Send(httplib::DataSink& sink, const std::string& text) {
  return sink.write(text.data(), text.size());
}

// One call of the chunked provider: sends what is new, else waits a slice. false aborts.
bool Pump(Stream& s, const EventStreamOptions& options, const std::atomic<bool>& stopping,
          EventJsonCache& json, const std::function<bool()>& job_ended, httplib::DataSink& sink) {
  const std::uint64_t generation = s.signal->generation();
  std::vector<crater::v1::JobEvent> events;
  try {
    events = s.reader.read_new();
  } catch (const crater::EventLogError& e) {
    // A log damaged on disk: the events before the damage were sent; say so and end.
    Send(sink, "event: error\ndata: " + ErrorJson(std::string("damaged: ") + e.what()) + "\n\n");
    sink.done();
    return true;
  }
  for (const auto& event : events) {
    if (event.seq() <= s.last_sent) continue;
    const auto data = json.Json(s.job_id, event);
    if (!Send(sink, "id: " + std::to_string(event.seq()) + "\ndata: " + *data + "\n\n"))
      return false;
    s.relay.CountRelayed();
    s.last_sent = event.seq();
    s.next_heartbeat = Clock::now() + options.heartbeat;
    const bool limit = options.events_per_stream > 0 && ++s.sent >= options.events_per_stream;
    if (crater::is_terminal(event) || limit) {
      sink.done();
      return true;
    }
  }
  if (s.ended || stopping || s.signal->closed()) {
    sink.done();
    return true;
  }
  const auto now = Clock::now();
  if (now >= s.next_heartbeat) {
    if (!Send(sink, ": heartbeat " + std::to_string(s.last_sent) + "\n\n")) return false;
    s.next_heartbeat = now + options.heartbeat;
    s.ended = job_ended();  // read the log once more, then stop
    return true;
  }
  s.signal->WaitPast(generation,
                     std::min(kSlice, std::chrono::duration_cast<std::chrono::milliseconds>(
                                          s.next_heartbeat - now)));
  return true;
}

}  // namespace

void EventStreams::Serve(const crater::v1::Job& job, std::uint64_t after_seq,
                         std::function<bool()> job_ended, httplib::Response& res) {
  const auto log = layout_.events(job.id());
  if (Ended(job.state())) {
    const auto last = crater::last_event(log);
    if (!last || last->seq() <= after_seq) {
      res.status = 204;
      return;
    }
  }
  if (++open_ > options_.max_streams) {
    --open_;
    res.status = 503;
    res.set_header("Retry-After", "5");
    res.set_content(ErrorJson("too many open event streams; retry later"), "application/json");
    return;
  }
  auto stream =
      std::make_shared<Stream>(relay_, job.id(), relay_.Signal(job.id(), log), log, after_seq);
  stream->ended = Ended(job.state());
  stream->next_heartbeat = Clock::now() + options_.heartbeat;
  res.set_header("Cache-Control", "no-store");
  res.set_header("X-Accel-Buffering", "no");  // a reverse proxy must not hold events back
  // The reconnection delay is sent first, in its own chunk.
  auto started = std::make_shared<bool>(false);
  res.set_chunked_content_provider(
      "text/event-stream",
      [this, stream, started, job_ended = std::move(job_ended)](std::size_t,
                                                                httplib::DataSink& sink) {
        if (!*started) {
          *started = true;
          return Send(sink, "retry: 1000\n\n");
        }
        return Pump(*stream, options_, stopping_, json_, job_ended, sink);
      },
      [this](bool) { --open_; });
}

}  // namespace craterd::dashboard
