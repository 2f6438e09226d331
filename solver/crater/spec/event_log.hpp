// The job's event log (proto/crater/v1/events.proto): varint-length-delimited JobEvent
// messages with contiguous sequence numbers. One process appends at a time (the daemon before
// and after the solver, the solver's rank 0 while it runs); readers follow the file as it grows.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "crater/state/progress.hpp"
#include "crater/state/run_result.hpp"
#include "crater/v1/events.pb.h"

namespace crater {

class EventLogError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Follows one log from the start. Each reader keeps its own position, so readers are
// independent: a slow one only falls behind in the file (the file is the buffer).
class EventLogReader {
 public:
  explicit EventLogReader(std::filesystem::path path) : path_(std::move(path)) {}

  // Complete events written since the previous call, from at most max_bytes of the file (or
  // the one record that starts there, when it is longer), so a replay of a large log holds one
  // chunk at a time: call again until it returns none. None while the file does not exist.
  // A truncated last record is left for the next call: its writer is still appending it.
  // Throws EventLogError on a record that cannot be parsed.
  std::vector<v1::JobEvent> read_new(std::size_t max_bytes = kChunkBytes);

  static constexpr std::size_t kChunkBytes = 1u << 20;

  // Byte offset just past the last complete record read.
  std::uint64_t offset() const { return offset_; }

 private:
  std::filesystem::path path_;
  std::uint64_t offset_ = 0;
};

// Every complete event of a log (a missing file is an empty log), in bounded chunks; all of
// them at once; the last one (without parsing the others).
void for_each_event(const std::filesystem::path& path,
                    const std::function<void(v1::JobEvent&&)>& visit);
std::vector<v1::JobEvent> read_event_log(const std::filesystem::path& path);
std::optional<v1::JobEvent> last_event(const std::filesystem::path& path);

// The last impact step that each kind of streamed event reached in a log (-1: none). A run
// resumed from a checkpoint (crater-solve --resume) repeats the steps after its checkpoint
// bit for bit, so it streams only events beyond these and the log reads as one run.
struct StreamedSteps {
  std::int64_t progress = -1;  // "impact" progress
  std::int64_t kinematics = -1;
  std::int64_t temperature = -1;
};
StreamedSteps streamed_impact_steps(const std::filesystem::path& path);

// True for the state changes that end a job (SUCCEEDED, FAILED, CANCELLED).
bool is_terminal(const v1::JobEvent& event);

v1::JobEvent state_event(v1::JobState state, const std::string& reason = "",
                         const std::string& phase = "");

// Appends to a log, continuing its sequence numbers. Opening it first cuts off a truncated
// record that a crashed writer left behind (it would otherwise hide every later event).
class EventLogWriter {
 public:
  explicit EventLogWriter(const std::filesystem::path& path);
  ~EventLogWriter();
  EventLogWriter(const EventLogWriter&) = delete;
  EventLogWriter& operator=(const EventLogWriter&) = delete;

  // Sets seq and the wall time, writes the record in one write; returns its seq.
  std::uint64_t append(v1::JobEvent event);

  void state(v1::JobState state, const std::string& reason = "", const std::string& phase = "");
  // SUCCEEDED, with the result file's SHA-256 (StateChange.result_sha256).
  void succeeded_with_result(const std::string& result_sha256);
  void progress(const Progress& p);
  // Projectile samples [first, size) of the series, as one batch.
  void kinematics(const KinematicsSeries& series, std::size_t first);
  void temperature(const TemperatureSlices& slices, std::size_t frame);
  void summary(const RunResult& result);

  std::uint64_t last_seq() const { return seq_; }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  std::uint64_t seq_ = 0;
};

// One event appended by a short-lived writer (the daemon's QUEUED, CANCELLED, FAILED).
inline std::uint64_t append_event(const std::filesystem::path& path, v1::JobEvent event) {
  return EventLogWriter(path).append(std::move(event));
}

}  // namespace crater
