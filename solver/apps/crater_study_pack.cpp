// crater-study-pack: one HDF5 file of a study (what DownloadStudy streams), made here because
// craterd keeps HDF5 out of its threads (DESIGN.md).
//   crater-study-pack --study STUDY.json --table TABLE.json --jobs DIR --out study.h5
// STUDY.json and TABLE.json are the crater.v1.Study and crater.v1.StudyTable in protobuf's JSON;
// DIR/<job id>/result.h5 are the members' results. The file holds:
//   /study       attributes id, name, owner; dataset definition (the study file as submitted)
//   /runs        one entry per member: member, point, replica, job_id, state, seed,
//                impact_x_m, impact_z_m, parameters/<axis>, and every RunSummary number
//                (NaN unless the member SUCCEEDED)
//   /points      one entry per point: point, n, parameters/<axis>, <observable>/{mean,sd,se}
//                (sd and se NaN where n < 2, mean NaN where n = 0)
//   /members/<member index>/projectile   the member's /observables/projectile, copied whole
//                (time series of position, velocity, acceleration, ... with their units)
// Written to <out>.tmp and renamed, so a reader never sees half a file.
#include <google/protobuf/util/json_util.h>
#include <hdf5.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "command_line.hpp"
#include "crater/files/atomic_output.hpp"
#include "crater/io/hdf5_error.hpp"
#include "crater/io/hdf5_file.hpp"
#include "crater/io/hdf5_read.hpp"
#include "crater/io/hdf5_write.hpp"
#include "crater/v1/study.pb.h"

namespace {

namespace fs = std::filesystem;
namespace v1 = crater::v1;
using namespace crater::io;

struct Options {
  fs::path study, table, jobs, out;
};

// Returns the exit code when there is nothing to run (help, version, a usage mistake).
std::optional<int> parse(int argc, char** argv, Options* o) {
  crater::apps::CommandLine cli(
      "crater-study-pack", "--study STUDY.json --table TABLE.json --jobs DIR --out study.h5",
      "Packs a study's table and its members' projectile series into one HDF5 file (what\n"
      "craterd's DownloadStudy streams).\n"
      "  --study STUDY.json   the crater.v1.Study as JSON\n"
      "  --table TABLE.json   the crater.v1.StudyTable as JSON\n"
      "  --jobs DIR           the members' results, DIR/<job id>/result.h5\n"
      "  --out study.h5       the file to write\n"
      "  --help, -h           this text;  --version  the version\n"
      "exit codes: 0 done, 1 failure (an unreadable input, an unwritable file), 2 bad arguments\n");
  std::string study, table, jobs, out;
  cli.value("--study", &study);
  cli.value("--table", &table);
  cli.value("--jobs", &jobs);
  cli.value("--out", &out);
  if (const auto code = cli.parse(argc, argv)) return code;
  if (study.empty() || table.empty() || jobs.empty() || out.empty()) {
    return cli.usage_error("--study, --table, --jobs and --out are required");
  }
  *o = {study, table, jobs, out};
  return std::nullopt;
}

template <class Message>
Message read_json(const fs::path& path) {
  std::ifstream file(path);
  std::ostringstream text;
  text << file.rdbuf();
  Message m;
  if (!file || !google::protobuf::util::JsonStringToMessage(text.str(), &m).ok()) {
    throw std::runtime_error("cannot read " + path.string());
  }
  return m;
}

double summary_value(const v1::RunSummary& s, const std::string& name) {
  const auto* f = s.GetDescriptor()->FindFieldByName(name);
  const auto* r = s.GetReflection();
  return f->cpp_type() == google::protobuf::FieldDescriptor::CPPTYPE_DOUBLE ? r->GetDouble(s, f)
                                                                            : r->GetInt32(s, f);
}

std::vector<std::string> parameter_column(
    const google::protobuf::Map<std::string, std::string>* const* rows, std::size_t n,
    const std::string& axis) {
  std::vector<std::string> column;
  for (std::size_t i = 0; i < n; ++i)
    column.push_back(rows[i]->count(axis) ? rows[i]->at(axis) : "");
  return column;
}

void write_runs(hid_t file, const v1::StudyTable& t) {
  Hdf5Handle runs = create_group(file, "runs");
  std::vector<std::int64_t> member, point, replica, seed;
  std::vector<double> x, z;
  std::vector<std::string> job, state;
  std::vector<const google::protobuf::Map<std::string, std::string>*> params;
  for (const auto& row : t.runs()) {
    const auto& m = row.member();
    member.push_back(m.index());
    point.push_back(m.point());
    replica.push_back(m.replica());
    seed.push_back(static_cast<std::int64_t>(m.seed()));
    x.push_back(m.impact_x_m());
    z.push_back(m.impact_z_m());
    job.push_back(m.job_id());
    state.push_back(v1::JobState_Name(m.state()));
    params.push_back(&m.parameters());
  }
  write_vector(runs.get(), "member", member);
  write_vector(runs.get(), "point", point);
  write_vector(runs.get(), "replica", replica);
  write_vector(runs.get(), "seed", seed);
  write_string_attribute(write_vector(runs.get(), "impact_x_m", x).get(), "unit", "m");
  write_string_attribute(write_vector(runs.get(), "impact_z_m", z).get(), "unit", "m");
  write_strings(runs.get(), "job_id", job);
  write_strings(runs.get(), "state", state);
  Hdf5Handle by_axis = create_group(runs.get(), "parameters");
  for (const auto& axis : t.axis_names())
    write_strings(by_axis.get(), axis, parameter_column(params.data(), params.size(), axis));
  for (const auto& name : t.observable_names()) {
    std::vector<double> values;
    for (const auto& row : t.runs()) {
      values.push_back(row.member().state() == v1::SUCCEEDED ? summary_value(row.summary(), name)
                                                             : std::nan(""));
    }
    write_vector(runs.get(), name, values);
  }
}

void write_points(hid_t file, const v1::StudyTable& t) {
  Hdf5Handle points = create_group(file, "points");
  std::vector<std::int64_t> point, n;
  std::vector<const google::protobuf::Map<std::string, std::string>*> params;
  for (const auto& p : t.points()) {
    point.push_back(p.point());
    n.push_back(p.n());
    params.push_back(&p.parameters());
  }
  write_vector(points.get(), "point", point);
  write_vector(points.get(), "n", n);
  Hdf5Handle by_axis = create_group(points.get(), "parameters");
  for (const auto& axis : t.axis_names())
    write_strings(by_axis.get(), axis, parameter_column(params.data(), params.size(), axis));
  for (const auto& name : t.observable_names()) {
    Hdf5Handle group = create_group(points.get(), name);
    std::vector<double> mean, sd, se;
    for (const auto& p : t.points()) {
      const v1::Statistic s =
          p.observables().count(name) ? p.observables().at(name) : v1::Statistic();
      // Undefined statistics are NaN, not the message's 0: no zero error bars from one run.
      mean.push_back(s.n() > 0 ? s.mean() : std::nan(""));
      sd.push_back(s.n() > 1 ? s.sd() : std::nan(""));
      se.push_back(s.n() > 1 ? s.se() : std::nan(""));
    }
    write_vector(group.get(), "mean", mean);
    write_vector(group.get(), "sd", sd);
    write_vector(group.get(), "se", se);
  }
}

// Copies each SUCCEEDED member's /observables/projectile group whole (H5Ocopy keeps the
// datasets, their step/time/value layout and their unit attributes).
void write_members(hid_t file, const v1::StudyTable& t, const fs::path& jobs) {
  Hdf5Handle members = create_group(file, "members");
  for (const auto& row : t.runs()) {
    const auto& m = row.member();
    if (m.state() != v1::SUCCEEDED) continue;
    const Hdf5Handle source = open_file_read_only(jobs / m.job_id() / "result.h5");
    Hdf5Handle member = create_group(members.get(), std::to_string(m.index()));
    write_fixed_string_attribute(member.get(), "job_id", m.job_id());
    write_attribute(member.get(), "point", m.point());
    write_attribute(member.get(), "replica", m.replica());
    check_status(H5Ocopy(source.get(), "observables/projectile", member.get(), "projectile",
                         H5P_DEFAULT, H5P_DEFAULT),
                 "copying the projectile series of job " + m.job_id());
  }
}

void pack(const Options& o) {
  const auto study = read_json<v1::Study>(o.study);
  const auto table = read_json<v1::StudyTable>(o.table);
  AtomicOutput output(o.out);
  {
    Hdf5Handle file = create_file(output.temporary_path());
    Hdf5Handle group = create_group(file.get(), "study");
    write_fixed_string_attribute(group.get(), "id", study.id());
    write_fixed_string_attribute(group.get(), "name", study.name());
    write_fixed_string_attribute(group.get(), "owner", study.owner());
    write_string(group.get(), "definition", study.study_json());
    write_runs(file.get(), table);
    write_points(file.get(), table);
    write_members(file.get(), table, o.jobs);
  }
  output.commit();
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const auto code = parse(argc, argv, &o)) return *code;
  try {
    pack(o);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "crater-study-pack: %s\n", e.what());
    return 1;
  }
}
