#include "crater/spec/event_log.hpp"

#include <fcntl.h>
#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iterator>

#include "crater/spec/summary_json.hpp"

namespace crater {

namespace {

namespace fs = std::filesystem;
using v1::JobEvent;

// A record longer than this is corruption, not an event (a θ slice is at most a few MB).
constexpr std::uint32_t kMaxRecordBytes = 64u << 20;

// At most max_bytes of the file from offset ("" past its end or when it does not exist). The
// buffer is what is there, not max_bytes: a watcher polling a small log allocates little.
std::string read_from(const fs::path& path, std::uint64_t offset, std::size_t max_bytes) {
  std::ifstream file(path, std::ios::binary | std::ios::ate);
  if (!file) return {};
  const auto end = static_cast<std::uint64_t>(std::max<std::streamoff>(file.tellg(), 0));
  if (end <= offset) return {};
  file.seekg(static_cast<std::streamoff>(offset));
  std::string bytes(static_cast<std::size_t>(std::min<std::uint64_t>(max_bytes, end - offset)),
                    '\0');
  file.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  bytes.resize(static_cast<std::size_t>(std::max<std::streamsize>(file.gcount(), 0)));
  return bytes;
}

// The bytes (length prefix + body) of the record starting at bytes[0]; 0 while its length is
// still being written.
std::size_t record_span(const std::string& bytes) {
  google::protobuf::io::CodedInputStream in(
      reinterpret_cast<const std::uint8_t*>(bytes.data()),
      static_cast<int>(std::min<std::size_t>(bytes.size(), 10)));
  std::uint32_t size = 0;
  if (!in.ReadVarint32(&size)) return 0;
  if (size > kMaxRecordBytes) {
    throw EventLogError("events.log: an event record of " + std::to_string(size) + " bytes");
  }
  return static_cast<std::size_t>(in.CurrentPosition()) + size;
}

// Parses the complete records at the start of bytes (which start at byte `at` of the file);
// returns the bytes they span. A damaged record ends the parse after the good ones before it,
// so that they are delivered; it throws (naming its byte in the file) when it comes first.
std::size_t parse_records(const std::string& bytes, std::vector<JobEvent>& out,
                          std::uint64_t at = 0) {
  const auto* data = reinterpret_cast<const std::uint8_t*>(bytes.data());
  std::size_t consumed = 0;
  const auto damaged = [&](const std::string& what) -> std::size_t {
    if (consumed > 0) return consumed;
    throw EventLogError("events.log: " + what + " at byte " + std::to_string(at + consumed));
  };
  while (consumed < bytes.size()) {
    google::protobuf::io::CodedInputStream in(data + consumed,
                                              static_cast<int>(bytes.size() - consumed));
    std::uint32_t size = 0;
    if (!in.ReadVarint32(&size)) break;  // the length itself is still being written
    if (size > kMaxRecordBytes)
      return damaged("an event record of " + std::to_string(size) + " bytes");
    const auto header = static_cast<std::size_t>(in.CurrentPosition());
    if (bytes.size() - consumed - header < size) break;  // the body is still being written
    JobEvent event;
    if (!event.ParseFromArray(data + consumed + header, static_cast<int>(size))) {
      return damaged("an unreadable event record");
    }
    out.push_back(std::move(event));
    consumed += header + size;
  }
  return consumed;
}

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

void write_all(int fd, const std::string& bytes, const fs::path& path) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0)
      throw EventLogError("cannot append to " + path.string() + ": " + std::strerror(errno));
    done += static_cast<std::size_t>(n);
  }
}

void add_vectors(const std::vector<Vec3>& v, std::size_t first,
                 google::protobuf::RepeatedField<double>* out) {
  for (std::size_t k = first; k < v.size(); ++k) {
    out->Add(v[k].x());
    out->Add(v[k].y());
    out->Add(v[k].z());
  }
}

}  // namespace

std::vector<JobEvent> EventLogReader::read_new(std::size_t max_bytes) {
  std::vector<JobEvent> events;
  std::string bytes = read_from(path_, offset_, max_bytes);
  std::size_t consumed = parse_records(bytes, events, offset_);
  // A single record longer than the chunk: read exactly that record.
  if (consumed == 0 && bytes.size() == max_bytes) {
    const std::size_t span = record_span(bytes);
    if (span > bytes.size())
      consumed = parse_records(read_from(path_, offset_, span), events, offset_);
  }
  offset_ += consumed;
  return events;
}

void for_each_event(const fs::path& path, const std::function<void(JobEvent&&)>& visit) {
  EventLogReader reader(path);
  for (auto events = reader.read_new(); !events.empty(); events = reader.read_new()) {
    for (auto& event : events) visit(std::move(event));
  }
}

std::vector<JobEvent> read_event_log(const fs::path& path) {
  std::vector<JobEvent> all;
  for_each_event(path, [&](JobEvent&& event) { all.push_back(std::move(event)); });
  return all;
}

// Walks the length prefixes only (one small pread per record), then parses the last record:
// GetJob and ListJobs ask this of every running job, whose log may be hundreds of MB.
std::optional<JobEvent> last_event(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  struct stat info {};
  const std::uint64_t size = ::fstat(fd, &info) == 0 ? static_cast<std::uint64_t>(info.st_size) : 0;
  std::uint64_t at = 0, last = 0;
  std::size_t last_span = 0;
  std::string header(10, '\0');
  while (at < size) {
    const ssize_t n = ::pread(fd, header.data(), header.size(), static_cast<off_t>(at));
    if (n <= 0) break;
    const std::size_t span = record_span(header.substr(0, static_cast<std::size_t>(n)));
    if (span == 0 || at + span > size) break;  // the writer is still appending it
    last = at;
    last_span = span;
    at += span;
  }
  ::close(fd);
  if (last_span == 0) return std::nullopt;
  std::vector<JobEvent> events;
  parse_records(read_from(path, last, last_span), events, last);
  if (events.empty()) return std::nullopt;
  return std::move(events.back());
}

StreamedSteps streamed_impact_steps(const std::filesystem::path& path) {
  StreamedSteps steps;
  for_each_event(path, [&steps](v1::JobEvent&& e) {
    if (e.has_progress() && e.progress().phase() == "impact") {
      steps.progress = std::max(steps.progress, e.progress().step());
    } else if (e.has_kinematics()) {
      for (const std::int64_t step : e.kinematics().step())
        steps.kinematics = std::max(steps.kinematics, step);
    } else if (e.has_temperature()) {
      steps.temperature = std::max(steps.temperature, e.temperature().step());
    }
  });
  return steps;
}

bool is_terminal(const JobEvent& event) {
  if (!event.has_state()) return false;
  const auto s = event.state().state();
  return s == v1::SUCCEEDED || s == v1::FAILED || s == v1::CANCELLED;
}

JobEvent state_event(v1::JobState state, const std::string& reason, const std::string& phase) {
  JobEvent event;
  event.mutable_state()->set_state(state);
  event.mutable_state()->set_reason(reason);
  event.mutable_state()->set_phase(phase);
  return event;
}

EventLogWriter::EventLogWriter(const fs::path& path) : path_(path) {
  EventLogReader reader(path);
  for (auto events = reader.read_new(); !events.empty(); events = reader.read_new())
    seq_ = events.back().seq();
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw EventLogError("cannot open " + path.string() + ": " + std::strerror(errno));
  const auto end = static_cast<off_t>(reader.offset());
  if (::ftruncate(fd_, end) != 0 || ::lseek(fd_, end, SEEK_SET) != end) {
    ::close(fd_);
    throw EventLogError("cannot truncate " + path.string() + ": " + std::strerror(errno));
  }
}

EventLogWriter::~EventLogWriter() {
  if (fd_ >= 0) ::close(fd_);
}

std::uint64_t EventLogWriter::append(JobEvent event) {
  event.set_seq(seq_ + 1);
  event.set_unix_time_s(unix_now());
  std::string record;
  {
    google::protobuf::io::StringOutputStream raw(&record);
    google::protobuf::io::CodedOutputStream out(&raw);
    out.WriteVarint32(static_cast<std::uint32_t>(event.ByteSizeLong()));
    event.SerializeWithCachedSizes(&out);
  }
  // One write: a reader sees all of the record or a prefix it leaves for later. A write that
  // fails part way (a full disk) is cut off again, so that the next record, once there is room,
  // follows the last whole one instead of a torn one in the middle of the log.
  const off_t start = ::lseek(fd_, 0, SEEK_CUR);
  try {
    write_all(fd_, record, path_);
  } catch (const EventLogError&) {
    if (start >= 0 && ::ftruncate(fd_, start) == 0) ::lseek(fd_, start, SEEK_SET);
    throw;
  }
  ::fdatasync(fd_);
  return ++seq_;
}

void EventLogWriter::state(v1::JobState state, const std::string& reason,
                           const std::string& phase) {
  append(state_event(state, reason, phase));
}

void EventLogWriter::succeeded_with_result(const std::string& result_sha256) {
  JobEvent event = state_event(v1::SUCCEEDED);
  event.mutable_state()->set_result_sha256(result_sha256);
  append(std::move(event));
}

void EventLogWriter::progress(const Progress& p) {
  JobEvent e;
  v1::Progress* out = e.mutable_progress();
  out->set_phase(p.phase);
  out->set_step(p.step);
  out->set_simulated_time_s(p.simulated_time);
  out->set_wall_seconds(p.wall_seconds);
  out->set_fraction_done(p.fraction_done);
  const bool known = p.fraction_done > 0.0 && p.fraction_done <= 1.0;
  out->set_eta_seconds(known ? p.wall_seconds * (1.0 - p.fraction_done) / p.fraction_done : -1.0);
  out->set_steps_per_second(p.wall_seconds > 0.0 ? static_cast<double>(p.step) / p.wall_seconds
                                                 : 0.0);
  out->set_message(p.message);
  append(std::move(e));
}

void EventLogWriter::kinematics(const KinematicsSeries& s, std::size_t first) {
  if (first >= s.time.size()) return;
  JobEvent e;
  v1::KinematicsBatch* out = e.mutable_kinematics();
  for (std::size_t k = first; k < s.time.size(); ++k) {
    out->add_step(s.step[k]);
    out->add_time_s(s.time[k]);
  }
  add_vectors(s.position, first, out->mutable_position_m());
  add_vectors(s.velocity, first, out->mutable_velocity_m_s());
  add_vectors(s.acceleration, first, out->mutable_acceleration_m_s2());
  add_vectors(s.angular_velocity, first, out->mutable_angular_velocity_rad_s());
  add_vectors(s.contact_force, first, out->mutable_contact_force_n());
  append(std::move(e));
}

void EventLogWriter::temperature(const TemperatureSlices& slices, std::size_t frame) {
  JobEvent e;
  v1::TemperatureSlice* out = e.mutable_temperature();
  out->set_step(slices.step[frame]);
  out->set_time_s(slices.time[frame]);
  out->set_nx(slices.grid.nx);
  out->set_ny(slices.grid.ny);
  out->set_origin_x_m(slices.grid.origin_u);
  out->set_origin_y_m(slices.grid.origin_v);
  out->set_cell_m(slices.grid.cell);
  out->set_plane_z_m(slices.plane_z);
  out->mutable_theta_m2_s2()->Add(slices.theta[frame].begin(), slices.theta[frame].end());
  out->mutable_grain_count()->Add(slices.grain_count[frame].begin(),
                                  slices.grain_count[frame].end());
  append(std::move(e));
}

void EventLogWriter::summary(const RunResult& result) {
  JobEvent e;
  *e.mutable_summary() = summary_message(result);
  append(std::move(e));
}

}  // namespace crater
