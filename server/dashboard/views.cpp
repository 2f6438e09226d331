#include "server/dashboard/views.hpp"

#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/time_util.h>

#include "crater/v1/scene.pb.h"

namespace craterd::dashboard {
namespace {

using google::protobuf::Struct;
using google::protobuf::Value;

Value Number(double x) {
  Value v;
  v.set_number_value(x);
  return v;
}

Value Text(const std::string& s) {
  Value v;
  v.set_string_value(s);
  return v;
}

Value Flag(bool b) {
  Value v;
  v.set_bool_value(b);
  return v;
}

double Seconds(const google::protobuf::Timestamp& t) {
  return static_cast<double>(google::protobuf::util::TimeUtil::TimestampToNanoseconds(t)) * 1e-9;
}

std::string Print(const google::protobuf::Message& message) {
  std::string text;
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;
  if (!google::protobuf::util::MessageToJsonString(message, &text, options).ok()) return "{}";
  return text;
}

// The spec was admitted at submission, so it parses; the name is only a label.
std::string SceneName(const std::string& spec_json) {
  crater::v1::SceneSpec spec;
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = true;
  if (!google::protobuf::util::JsonStringToMessage(spec_json, &spec, options).ok()) return "";
  return spec.has_name() ? spec.name() : "scene";
}

void AddProgress(const LiveStatus& live, Struct& row) {
  auto& f = *row.mutable_fields();
  const bool known = live.progress.has_value();
  f["phase"] = Text(live.phase);
  f["fraction_done"] = Number(known ? live.progress->fraction_done() : -1);
  f["eta_seconds"] = Number(known ? live.progress->eta_seconds() : -1);
  f["step"] = Number(known ? static_cast<double>(live.progress->step()) : -1);
}

Struct JobRow(const crater::v1::Job& job, const LiveStatus& live, bool with_spec) {
  Struct row;
  auto& f = *row.mutable_fields();
  f["id"] = Text(job.id());
  f["owner"] = Text(job.owner());
  f["kind"] = Text(crater::v1::JobKind_Name(job.kind()));
  f["state"] = Text(crater::v1::JobState_Name(job.state()));
  f["reason"] = Text(job.reason());
  f["scene"] = Text(SceneName(job.spec_json()));
  f["grains"] = Number(static_cast<double>(job.grains()));
  f["create_time"] = Number(Seconds(job.create_time()));
  f["start_time"] = Number(Seconds(job.start_time()));
  f["finish_time"] = Number(Seconds(job.finish_time()));
  f["last_seq"] = Number(static_cast<double>(job.last_seq()));
  f["bed_hash"] = Text(job.bed_hash());
  f["resumes"] = Number(job.resumes());
  f["resumed_from"] = Text(job.resumed_from());
  AddProgress(live, row);
  if (with_spec) f["spec_json"] = Text(job.spec_json());
  return row;
}

}  // namespace

std::string JobJson(const crater::v1::Job& job, const LiveStatus& live, bool with_spec) {
  return Print(JobRow(job, live, with_spec));
}

std::string JobListJson(const std::vector<std::pair<crater::v1::Job, LiveStatus>>& jobs,
                        const crater::server::User& user) {
  Struct list;
  auto& f = *list.mutable_fields();
  auto& rows = *f["jobs"].mutable_list_value();
  for (const auto& [job, live] : jobs)
    *rows.add_values()->mutable_struct_value() = JobRow(job, live, false);
  f["user"] = Text(user.name());
  f["admin"] = Flag(user.admin());
  return Print(list);
}

std::string BedsJson(const std::vector<crater::v1::Bed>& beds) {
  crater::v1::ListBedsResponse response;
  for (const auto& bed : beds) *response.add_beds() = bed;
  return Print(response);
}

std::string EventJson(const crater::v1::JobEvent& event) {
  std::string text;
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  if (!google::protobuf::util::MessageToJsonString(event, &text, options).ok()) return "{}";
  return text;  // one line: SSE data must not contain a bare newline
}

std::string StudyJson(const crater::v1::Study& study) { return Print(study); }

std::string StudyListJson(std::vector<crater::v1::Study> studies) {
  crater::v1::ListStudiesResponse list;
  for (auto& study : studies) {
    study.clear_study_json();
    *list.add_studies() = std::move(study);
  }
  return Print(list);
}

std::string StudyTableJson(const crater::v1::StudyTable& table) { return Print(table); }

std::string ErrorJson(const std::string& message) {
  Struct error;
  (*error.mutable_fields())["error"] = Text(message);
  return Print(error);
}

}  // namespace craterd::dashboard
