// The job's event log (proto/crater/v1/events.proto): length-delimited JobEvent messages with
// contiguous sequence numbers, appended by one writer at a time and tailed by the server.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "crater/progress.hpp"
#include "crater/run_result.hpp"
#include "crater/v1/events.pb.h"

namespace crater {

// Every complete event of a log, in order; a truncated last record (a writer still appending
// it) is left out. A missing file is an empty log.
std::vector<v1::JobEvent> read_event_log(const std::filesystem::path& path);

class EventLogWriter {
 public:
  // Appends to `path`, continuing the sequence numbers of the events already there.
  explicit EventLogWriter(const std::filesystem::path& path);

  void state(v1::JobState state, const std::string& reason = "", const std::string& phase = "");
  void progress(const Progress& p);
  // Projectile samples [first, size) of the series, as one batch.
  void kinematics(const KinematicsSeries& series, std::size_t first);
  void temperature(const TemperatureSlices& slices, std::size_t frame);
  void summary(const RunResult& result);

  std::uint64_t last_seq() const { return seq_; }

 private:
  void append(v1::JobEvent& event);

  std::filesystem::path path_;
  std::ofstream out_;
  std::uint64_t seq_ = 0;
};

}  // namespace crater
