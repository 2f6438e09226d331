#include "crater/spec/event_log.hpp"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>

#include <chrono>
#include <iterator>
#include <stdexcept>

#include "crater/spec/summary_json.hpp"

namespace crater {

namespace {

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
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

std::vector<v1::JobEvent> read_event_log(const std::filesystem::path& path) {
  std::vector<v1::JobEvent> events;
  std::ifstream in(path, std::ios::binary);
  if (!in) return events;
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  google::protobuf::io::ArrayInputStream array(bytes.data(), static_cast<int>(bytes.size()));
  google::protobuf::io::CodedInputStream input(&array);
  while (true) {
    std::uint32_t size = 0;
    if (!input.ReadVarint32(&size)) break;  // end of the log (or a cut-off length)
    const auto limit = input.PushLimit(static_cast<int>(size));
    v1::JobEvent event;
    const bool complete = input.BytesUntilLimit() == static_cast<int>(size) &&
                          event.ParseFromCodedStream(&input) && input.BytesUntilLimit() == 0;
    input.PopLimit(limit);
    if (!complete) break;  // a record still being written
    events.push_back(std::move(event));
  }
  return events;
}

EventLogWriter::EventLogWriter(const std::filesystem::path& path) : path_(path) {
  const std::vector<v1::JobEvent> existing = read_event_log(path);
  if (!existing.empty()) seq_ = existing.back().seq();
  out_.open(path, std::ios::binary | std::ios::app);
  if (!out_) throw std::runtime_error("cannot append to the event log " + path.string());
}

void EventLogWriter::append(v1::JobEvent& event) {
  event.set_seq(++seq_);
  event.set_unix_time_s(unix_now());
  std::string record;
  {
    google::protobuf::io::StringOutputStream stream(&record);
    google::protobuf::io::CodedOutputStream coded(&stream);
    coded.WriteVarint32(static_cast<std::uint32_t>(event.ByteSizeLong()));
    event.SerializeWithCachedSizes(&coded);
  }
  out_.write(record.data(), static_cast<std::streamsize>(record.size()));
  out_.flush();  // a watcher sees each event as soon as it is written
  if (!out_) throw std::runtime_error("cannot append to the event log " + path_.string());
}

void EventLogWriter::state(v1::JobState state, const std::string& reason, const std::string& phase) {
  v1::JobEvent e;
  e.mutable_state()->set_state(state);
  e.mutable_state()->set_reason(reason);
  e.mutable_state()->set_phase(phase);
  append(e);
}

void EventLogWriter::progress(const Progress& p) {
  v1::JobEvent e;
  v1::Progress* out = e.mutable_progress();
  out->set_phase(p.phase);
  out->set_step(p.step);
  out->set_simulated_time_s(p.simulated_time);
  out->set_wall_seconds(p.wall_seconds);
  out->set_fraction_done(p.fraction_done);
  const bool known = p.fraction_done > 0.0 && p.fraction_done <= 1.0;
  out->set_eta_seconds(known ? p.wall_seconds * (1.0 - p.fraction_done) / p.fraction_done : -1.0);
  out->set_steps_per_second(p.wall_seconds > 0.0 ? static_cast<double>(p.step) / p.wall_seconds : 0.0);
  out->set_message(p.message);
  append(e);
}

void EventLogWriter::kinematics(const KinematicsSeries& s, std::size_t first) {
  if (first >= s.time.size()) return;
  v1::JobEvent e;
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
  append(e);
}

void EventLogWriter::temperature(const TemperatureSlices& slices, std::size_t frame) {
  v1::JobEvent e;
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
  out->mutable_grain_count()->Add(slices.grain_count[frame].begin(), slices.grain_count[frame].end());
  append(e);
}

void EventLogWriter::summary(const RunResult& result) {
  v1::JobEvent e;
  *e.mutable_summary() = summary_message(result);
  append(e);
}

}  // namespace crater
