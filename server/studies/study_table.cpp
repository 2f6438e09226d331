#include "server/studies/study_table.hpp"

#include <cmath>

#include "server/common/job_state.hpp"

namespace craterd {
namespace {

namespace pb = google::protobuf;

std::vector<const pb::FieldDescriptor*> NumericFields() {
  std::vector<const pb::FieldDescriptor*> fields;
  const pb::Descriptor* d = crater::v1::RunSummary::descriptor();
  for (int i = 0; i < d->field_count(); ++i) {
    const pb::FieldDescriptor* f = d->field(i);
    if (f->is_repeated()) continue;
    if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_DOUBLE ||
        f->cpp_type() == pb::FieldDescriptor::CPPTYPE_INT32) {
      fields.push_back(f);
    }
  }
  return fields;
}

double Value(const crater::v1::RunSummary& s, const pb::FieldDescriptor* f) {
  const pb::Reflection* r = s.GetReflection();
  return f->cpp_type() == pb::FieldDescriptor::CPPTYPE_DOUBLE ? r->GetDouble(s, f)
                                                              : r->GetInt32(s, f);
}

// Two-pass mean and sample variance (n - 1), which stays accurate for values far from zero.
crater::v1::Statistic Describe(const std::vector<double>& x) {
  crater::v1::Statistic s;
  const auto n = static_cast<double>(x.size());
  s.set_n(static_cast<int>(x.size()));
  if (x.empty()) return s;
  double sum = 0.0;
  for (const double v : x) sum += v;
  const double mean = sum / n;
  double squares = 0.0;
  for (const double v : x) squares += (v - mean) * (v - mean);
  const double sd = x.size() > 1 ? std::sqrt(squares / (n - 1.0)) : 0.0;
  s.set_mean(mean);
  s.set_sd(sd);
  s.set_se(sd / std::sqrt(n));
  return s;
}

}  // namespace

std::vector<std::string> ObservableNames() {
  std::vector<std::string> names;
  for (const auto* f : NumericFields()) names.push_back(f->name());
  return names;
}

void FillMemberCounts(const std::vector<MemberRecord>& members, crater::v1::Study& study) {
  study.set_members_total(static_cast<int>(members.size()));
  for (const MemberRecord& m : members) {
    switch (m.member.state()) {
      case crater::v1::RUNNING:
        study.set_members_running(study.members_running() + 1);
        break;
      case crater::v1::SUCCEEDED:
        study.set_members_succeeded(study.members_succeeded() + 1);
        break;
      case crater::v1::FAILED:
        study.set_members_failed(study.members_failed() + 1);
        break;
      case crater::v1::CANCELLED:
        study.set_members_cancelled(study.members_cancelled() + 1);
        break;
      default:
        study.set_members_queued(study.members_queued() + 1);
        break;
    }
  }
}

crater::v1::StudyTable BuildStudyTable(const crater::v1::Study& study,
                                       const std::vector<MemberRecord>& members) {
  crater::v1::StudyTable table;
  table.set_study_id(study.id());
  *table.mutable_axis_names() = study.axis_names();
  const auto fields = NumericFields();
  for (const auto* f : fields) table.add_observable_names(f->name());
  bool complete = true;
  std::vector<std::vector<const MemberRecord*>> by_point(static_cast<std::size_t>(study.points()));
  for (const MemberRecord& m : members) {
    auto* row = table.add_runs();
    *row->mutable_member() = m.member;
    if (m.summary) *row->mutable_summary() = *m.summary;
    complete = complete && Ended(m.member.state());
    const auto p = static_cast<std::size_t>(m.member.point());
    if (p < by_point.size()) by_point[p].push_back(&m);
  }
  table.set_complete(complete);
  for (std::size_t p = 0; p < by_point.size(); ++p) {
    auto* point = table.add_points();
    point->set_point(static_cast<int>(p));
    if (!by_point[p].empty())
      *point->mutable_parameters() = by_point[p].front()->member.parameters();
    std::vector<const crater::v1::RunSummary*> done;
    for (const MemberRecord* m : by_point[p]) {
      if (m->member.state() == crater::v1::SUCCEEDED && m->summary) done.push_back(&*m->summary);
    }
    point->set_n(static_cast<int>(done.size()));
    for (const auto* f : fields) {
      std::vector<double> x;
      for (const auto* s : done) x.push_back(Value(*s, f));
      (*point->mutable_observables())[f->name()] = Describe(x);
    }
  }
  return table;
}

}  // namespace craterd
