#include "crater_study.hpp"

#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <grpcpp/grpcpp.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "crater/v1/study.grpc.pb.h"
#include "server/common/job_state.hpp"
#include "session.hpp"

namespace crater_cli {
namespace {

namespace v1 = crater::v1;

// The CLI's error type and status mapping (session.hpp), so both commands exit alike.
using StudyCliError = CliError;

int exit_code_of(v1::JobState s) { return s == v1::FAILED ? 8 : s == v1::CANCELLED ? 9 : 0; }

const char* state_name(v1::JobState s) { return v1::JobState_Name(s).c_str(); }

// The observables the human-readable table shows, in the units `crater get` shows them (mm, ms;
// --csv and study.h5 have every observable in SI units, named with their unit).
struct Shown {
  const char* field;
  const char* label;
  double scale;
  const char* unit;
};
const Shown kShown[] = {{"penetration_depth_m", "delta", 1e3, "mm"},
                        {"crater_diameter_m", "D_c", 1e3, "mm"},
                        {"stopping_time_s", "t_c", 1e3, "ms"},
                        {"peak_acceleration_g", "a_peak/g", 1.0, ""}};

class Studies {
 public:
  Studies(const std::shared_ptr<grpc::Channel>& channel, std::string token)
      : stub_(v1::StudyService::NewStub(channel)), token_(std::move(token)) {}
  std::unique_ptr<grpc::ClientContext> context() const {
    auto c = std::make_unique<grpc::ClientContext>();
    if (!token_.empty()) c->AddMetadata("authorization", "Bearer " + token_);
    return c;
  }
  v1::StudyService::Stub& stub() { return *stub_; }

 private:
  std::unique_ptr<v1::StudyService::Stub> stub_;
  std::string token_;
};

void print_study(const v1::Study& s) {
  std::printf(
      "%s  %-9s  %s  \"%s\"  %d points x %d replicas = %d members (%d beds): %d done, %d running, "
      "%d queued, %d failed, %d cancelled%s%s\n",
      s.id().c_str(), state_name(s.state()), s.owner().c_str(), s.name().c_str(), s.points(),
      s.replicas(), s.members_total(), s.bed_hashes_size(), s.members_succeeded(),
      s.members_running(), s.members_queued(), s.members_failed(), s.members_cancelled(),
      s.reason().empty() ? "" : "  ", s.reason().c_str());
}

std::string parameters_text(const v1::StudyMember& m) {
  std::string text;
  for (const auto& [name, value] : m.parameters())
    text += (text.empty() ? "" : ", ") + name + " = " + value;
  return text.empty() ? "(base)" : text;
}

void print_member(const v1::StudyMember& m) {
  std::printf(
      "  member %3d  point %3d  replica %2d  job %s  %-9s  %s  seed %llu  at (%.4g, %.4g) m%s%s\n",
      m.index(), m.point(), m.replica(), m.job_id().c_str(), state_name(m.state()),
      parameters_text(m).c_str(), static_cast<unsigned long long>(m.seed()), m.impact_x_m(),
      m.impact_z_m(), m.reason().empty() ? "" : "  ", m.reason().c_str());
}

double field_of(const v1::RunSummary& s, const std::string& name) {
  const auto* f = s.GetDescriptor()->FindFieldByName(name);
  if (!f) return 0.0;
  const auto* r = s.GetReflection();
  return f->cpp_type() == google::protobuf::FieldDescriptor::CPPTYPE_DOUBLE ? r->GetDouble(s, f)
                                                                            : r->GetInt32(s, f);
}

void print_row(const v1::StudyRunRow& row) {
  std::printf("  row: member %d  %s ", row.member().index(), parameters_text(row.member()).c_str());
  for (const Shown& o : kShown) {
    std::printf(" %s %.4g%s%s", o.label, o.scale * field_of(row.summary(), o.field),
                *o.unit ? " " : "", o.unit);
  }
  std::printf("\n");
  for (const auto& w : row.summary().warnings()) std::printf("    warning: %s\n", w.c_str());
}

// The live view's running count of members done, running and queued.
void print_counts(Studies& s, const std::string& id) {
  v1::GetStudyRequest get;
  get.set_study_id(id);
  v1::Study study;
  if (!s.stub().GetStudy(s.context().get(), get, &study).ok()) return;
  std::printf("    %d/%d done, %d running, %d queued, %d failed, %d cancelled\n",
              study.members_succeeded(), study.members_total(), study.members_running(),
              study.members_queued(), study.members_failed(), study.members_cancelled());
}

// Follows the study's log to its end, resuming after a dropped connection.
int watch(Studies& s, const std::string& id) {
  std::uint64_t after = 0;
  for (int attempt = 0; attempt < 30; ++attempt) {
    v1::WatchStudyRequest request;
    request.set_study_id(id);
    request.set_after_seq(after);
    auto context = s.context();
    auto reader = s.stub().WatchStudy(context.get(), request);
    v1::WatchStudyResponse response;
    while (reader->Read(&response)) {
      if (!response.has_event()) continue;
      const auto& e = response.event();
      after = e.seq();
      if (e.has_member()) {
        print_member(e.member());
        print_counts(s, id);
      }
      if (e.has_row()) print_row(e.row());
      if (e.has_state()) {
        std::printf("[%llu] study %s%s%s\n", static_cast<unsigned long long>(e.seq()),
                    state_name(e.state().state()), e.state().reason().empty() ? "" : ": ",
                    e.state().reason().c_str());
        v1::GetStudyRequest get;
        get.set_study_id(id);
        v1::Study study;
        if (s.stub().GetStudy(s.context().get(), get, &study).ok()) print_study(study);
      }
      std::fflush(stdout);
      const auto state = e.state().state();
      if (e.has_state() && craterd::Ended(state)) {
        return exit_code_of(state);
      }
    }
    const grpc::Status status = reader->Finish();
    if (status.ok()) return 0;
    if (status.error_code() != grpc::StatusCode::UNAVAILABLE) check(status);
    std::this_thread::sleep_for(std::chrono::seconds(1));
  }
  throw StudyCliError{7, "study " + id + ": the server stayed unavailable"};
}

// A CSV number in its shortest form that reads back exactly (0.015, not %.17g's
// 0.014999999999999999); nan for NaN.
std::string csv_number(double x) {
  if (std::isnan(x)) return "nan";
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, x).ptr;
  return std::string(text, end);
}

void print_csv_runs(const v1::StudyTable& t) {
  std::printf("member,point,replica,job_id,state");
  for (const auto& a : t.axis_names()) std::printf(",%s", a.c_str());
  std::printf(",seed,impact_x_m,impact_z_m");
  for (const auto& o : t.observable_names()) std::printf(",%s", o.c_str());
  std::printf("\n");
  for (const auto& row : t.runs()) {
    const auto& m = row.member();
    std::printf("%d,%d,%d,%s,%s", m.index(), m.point(), m.replica(), m.job_id().c_str(),
                state_name(m.state()));
    for (const auto& a : t.axis_names())
      std::printf(",\"%s\"", m.parameters().count(a) ? m.parameters().at(a).c_str() : "");
    std::printf(",%llu,%s,%s", static_cast<unsigned long long>(m.seed()),
                csv_number(m.impact_x_m()).c_str(), csv_number(m.impact_z_m()).c_str());
    for (const auto& o : t.observable_names())
      std::printf(",%s", csv_number(field_of(row.summary(), o)).c_str());
    std::printf("\n");
  }
}

void print_csv_points(const v1::StudyTable& t) {
  std::printf("point,n");
  for (const auto& a : t.axis_names()) std::printf(",%s", a.c_str());
  for (const auto& o : t.observable_names())
    std::printf(",%s_mean,%s_sd,%s_se", o.c_str(), o.c_str(), o.c_str());
  std::printf("\n");
  for (const auto& p : t.points()) {
    std::printf("%d,%d", p.point(), p.n());
    for (const auto& a : t.axis_names())
      std::printf(",\"%s\"", p.parameters().count(a) ? p.parameters().at(a).c_str() : "");
    for (const auto& o : t.observable_names()) {
      const auto& st = p.observables().count(o) ? p.observables().at(o) : v1::Statistic();
      // Undefined statistics as nan (n < 2), as the Python client and study.h5 give them.
      const double nan = std::nan("");
      std::printf(",%s,%s,%s", csv_number(st.n() > 0 ? st.mean() : nan).c_str(),
                  csv_number(st.n() > 1 ? st.sd() : nan).c_str(),
                  csv_number(st.n() > 1 ? st.se() : nan).c_str());
    }
    std::printf("\n");
  }
}

void print_table(const v1::StudyTable& t) {
  std::printf("runs%s:\n", t.complete() ? "" : " (study still running)");
  for (const auto& row : t.runs()) print_row(row);
  std::printf("points (mean +- standard error over n runs):\n");
  for (const auto& p : t.points()) {
    std::string params;
    for (const auto& a : t.axis_names())
      params += (params.empty() ? "" : ", ") + a + " = " + p.parameters().at(a);
    std::printf("  point %d  %s  n = %d\n", p.point(), params.empty() ? "(base)" : params.c_str(),
                p.n());
    for (const Shown& o : kShown) {
      const auto& st = p.observables().at(o.field);
      if (st.n() > 1) {
        std::printf("      %-9s %.4g +- %.2g %s\n", o.label, o.scale * st.mean(), o.scale * st.se(),
                    o.unit);
      } else {  // one run: no spread
        std::printf("      %-9s %.4g %s\n", o.label, o.scale * st.mean(), o.unit);
      }
    }
  }
}

// Downloads the study's HDF5 file to out (as out.part until it is complete).
int fetch(Studies& s, const std::string& id, std::string out) {
  if (out.empty()) out = "study-" + id + ".h5";
  v1::DownloadStudyRequest request;
  request.set_study_id(id);
  auto context = s.context();
  auto reader = s.stub().DownloadStudy(context.get(), request);
  const std::string partial = out + ".part";
  std::ofstream file(partial, std::ios::binary);
  v1::ResultChunk chunk;
  std::uint64_t bytes = 0;
  while (reader->Read(&chunk)) {
    file.write(chunk.data().data(), static_cast<std::streamsize>(chunk.data().size()));
    bytes += chunk.data().size();
  }
  file.close();
  const grpc::Status status = reader->Finish();
  if (!status.ok()) std::remove(partial.c_str());
  check(status);
  if (std::rename(partial.c_str(), out.c_str()) != 0) throw StudyCliError{1, "cannot write " + out};
  std::printf("%s: %llu bytes\n", out.c_str(), static_cast<unsigned long long>(bytes));
  return 0;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw StudyCliError{3, "cannot read " + path};
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// A study file; its "base" is the scene itself or, as Python's submit_study takes it, the path
// of a scene file (relative to the study file's directory).
v1::StudyDefinition read_definition(const std::string& path) {
  google::protobuf::Struct file;
  auto status = google::protobuf::util::JsonStringToMessage(read_text(path), &file);
  if (!status.ok())
    throw StudyCliError{3, path + ": not a study file: " + std::string(status.message())};
  auto& fields = *file.mutable_fields();
  if (fields.count("base") && fields["base"].has_string_value()) {
    std::filesystem::path scene = fields["base"].string_value();
    if (scene.is_relative()) scene = std::filesystem::path(path).parent_path() / scene;
    google::protobuf::Struct spec;
    status = google::protobuf::util::JsonStringToMessage(read_text(scene.string()), &spec);
    if (!status.ok()) {
      throw StudyCliError{3, path + ": base: " + scene.string() +
                                 " is not a scene file: " + std::string(status.message())};
    }
    *fields["base"].mutable_struct_value() = spec;
  }
  std::string json;
  (void)google::protobuf::util::MessageToJsonString(file, &json);
  v1::StudyDefinition study;
  status = google::protobuf::util::JsonStringToMessage(json, &study);
  if (!status.ok())
    throw StudyCliError{3, path + ": not a study file: " + std::string(status.message())};
  return study;
}

int get(Studies& s, const std::string& id, bool json) {
  v1::GetStudyRequest request;
  request.set_study_id(id);
  v1::Study study;
  check(s.stub().GetStudy(s.context().get(), request, &study));
  if (json) {
    std::printf("%s\n", to_json(study).c_str());
    return 0;
  }
  print_study(study);
  for (const auto& m : study.members()) print_member(m);
  return 0;
}

int list(Studies& s) {
  v1::ListStudiesRequest request;
  do {
    v1::ListStudiesResponse page;
    check(s.stub().ListStudies(s.context().get(), request, &page));
    for (const auto& study : page.studies()) print_study(study);
    request.set_page_token(page.next_page_token());
  } while (!request.page_token().empty());
  return 0;
}

int cancel(Studies& s, const std::string& id) {
  v1::CancelStudyRequest request;
  request.set_study_id(id);
  v1::Study study;
  check(s.stub().CancelStudy(s.context().get(), request, &study));
  print_study(study);
  return 0;
}

int table(Studies& s, const std::string& id, bool csv, bool points) {
  v1::GetStudyTableRequest request;
  request.set_study_id(id);
  v1::StudyTable table;
  check(s.stub().GetStudyTable(s.context().get(), request, &table));
  if (!csv) {
    print_table(table);
  } else if (points) {
    print_csv_points(table);
  } else {
    print_csv_runs(table);
  }
  return 0;
}

int run(const StudyCommand& c, Studies& s) {
  const CommandArgs& a = c.args;
  const std::string id = a.positional.empty() ? "" : a.positional[0];
  if (c.name == "submit") {
    v1::SubmitStudyRequest request;
    *request.mutable_study() = read_definition(id);
    request.set_request_id(a.value("--request-id"));
    v1::Study study;
    check(s.stub().SubmitStudy(s.context().get(), request, &study));
    print_study(study);
    return a.has("--watch") ? watch(s, study.id()) : 0;
  }
  if (c.name == "watch") return watch(s, id);
  if (c.name == "get") return get(s, id, a.has("--json"));
  if (c.name == "list") return list(s);
  if (c.name == "cancel") return cancel(s, id);
  if (c.name == "table") return table(s, id, a.has("--csv"), a.has("--points"));
  if (c.name == "fetch") return fetch(s, id, a.value("-o"));
  throw StudyCliError{1, "study " + c.name + " is listed but not implemented"};
}

std::string study_usage() {
  return "usage: crater study COMMAND ... (crater study COMMAND --help for one)\n" +
         command_list(study_commands());
}

}  // namespace

const std::vector<CommandSpec>& study_commands() {
  static const std::vector<CommandSpec> commands = {
      {"study submit",
       {"STUDY.json"},
       {"--request-id ID"},
       {"--watch"},
       "expand, validate and queue a study (and follow it live with --watch)"},
      {"study watch", {"STUDY"}, {}, {}, "follow it live: members' states, rows as they land"},
      {"study get", {"STUDY"}, {}, {"--json"}, "its state, counts and members"},
      {"study list", {}, {}, {}, "your studies, newest first"},
      {"study cancel", {"STUDY"}, {}, {}, "cancel every member still queued or running"},
      {"study table",
       {"STUDY"},
       {},
       {"--csv", "--points"},
       "the runs (or, with --points, the aggregated rows)"},
      {"study fetch",
       {"STUDY"},
       {"-o FILE"},
       {},
       "one HDF5 file: the table and every member's projectile series"},
  };
  return commands;
}

std::optional<StudyCommand> parse_study_command(const std::vector<std::string>& words) {
  if (words.empty()) throw CliError{2, "study: which command?\n" + study_usage()};
  if (words[0] == "--help" || words[0] == "-h") {
    std::fputs(study_usage().c_str(), stdout);
    return std::nullopt;
  }
  const CommandSpec* spec = find_command(study_commands(), "study " + words[0]);
  if (spec == nullptr)
    throw CliError{2, "study: unknown command " + words[0] + "\n" + study_usage()};
  auto args = parse_command(*spec, std::vector<std::string>(words.begin() + 1, words.end()));
  if (!args) return std::nullopt;
  return StudyCommand{words[0], *args};
}

int run_study_command(const StudyCommand& command, const std::shared_ptr<grpc::Channel>& channel,
                      const std::string& token) {
  try {
    Studies studies(channel, token);
    return run(command, studies);
  } catch (const StudyCliError& e) {
    std::fprintf(stderr, "crater: %s\n", e.message.c_str());
    return e.code;
  }
}

}  // namespace crater_cli
