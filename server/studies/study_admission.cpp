#include "server/studies/study_admission.hpp"

#include <set>

#include "crater/admission/scene_validation.hpp"
#include "crater/spec/spec_adapter.hpp"
#include "server/launch/job_cost.hpp"

namespace craterd {
namespace {

bool SameField(const std::string& a, const std::string& b) {
  const auto within = [](const std::string& inner, const std::string& outer) {
    return inner.size() > outer.size() && inner.compare(0, outer.size(), outer) == 0 &&
           inner[outer.size()] == '.';
  };
  return a == b || within(a, b) || within(b, a);
}

// The study field responsible for a refused member spec field.
StudyError Traced(const crater::v1::StudyDefinition& study, const std::vector<std::string>& names,
                  const MemberPlan& member, const crater::SpecError& error) {
  const std::string where =
      " (member " + std::to_string(member.point) + "/" + std::to_string(member.replica) + ")";
  for (const AxisSetting& s : member.settings) {
    if (error.field().empty() || !SameField(error.field(), s.path)) continue;
    const std::string axis = "study.axes[" + std::to_string(s.axis) + "]";
    return StudyError(axis, axis + " (" + names[static_cast<std::size_t>(s.axis)] + ") value " +
                                s.value_json + " for " + s.path + ": " + error.what());
  }
  const int points = study.replicas().impact_points_size();
  if (points > 0 && SameField(error.field(), "projectile.impact_point")) {
    const std::string field =
        "study.replicas.impact_points[" + std::to_string(member.replica % points) + "]";
    return StudyError(field, field + ": " + error.what());
  }
  if (SameField(error.field(), "bed.seed") && !study.replicas().seeds().empty()) {
    return StudyError("study.replicas.seeds", std::string("study.replicas.seeds: ") + error.what());
  }
  return StudyError("study.base", std::string("study.base: ") + error.what() + where);
}

AdmittedMember AdmitMember(const crater::v1::StudyDefinition& study,
                           const std::vector<std::string>& names, MemberPlan plan,
                           const StudyLimits& limits) {
  if (plan.spec_json.size() > static_cast<std::size_t>(limits.max_spec_bytes)) {
    throw StudyError("study.base",
                     "study.base: a member's spec of " + std::to_string(plan.spec_json.size()) +
                         " bytes exceeds the limit of " + std::to_string(limits.max_spec_bytes));
  }
  crater::RunPlan run;
  try {
    run = crater::resolve(crater::scene_from_json(plan.spec_json));
  } catch (const crater::SpecError& e) {
    throw Traced(study, names, plan, e);
  }
  const crater::SceneConfig& scene = run.scene;
  AdmittedMember m;
  m.grains = crater::size_range(scene.size_distribution).count;
  if (m.grains > limits.max_grains_per_job) {
    throw StudyError("study.base", "study.base.size_distribution: " + std::to_string(m.grains) +
                                       " grains exceed the limit of " +
                                       std::to_string(limits.max_grains_per_job) +
                                       " per job for user " + limits.user);
  }
  m.bed_hash = crater::bed_spec_hash(scene);
  m.seed = scene.bed.seed;
  m.impact_x = scene.projectile.impact_x;
  m.impact_z = scene.projectile.impact_z;
  m.run = std::move(run);
  m.plan = std::move(plan);
  return m;
}

}  // namespace

AdmittedStudy AdmitStudy(const crater::v1::StudyDefinition& study, const StudyLimits& limits) {
  StudyPlan plan = ExpandStudy(study, limits.max_members);
  AdmittedStudy admitted;
  admitted.axis_names = plan.axis_names;
  admitted.points = plan.points;
  admitted.replicas = plan.replicas;
  std::set<std::string> beds;
  for (MemberPlan& member : plan.members) {
    AdmittedMember m = AdmitMember(study, plan.axis_names, std::move(member), limits);
    const bool prepares_bed = beds.insert(m.bed_hash).second;
    if (prepares_bed) admitted.bed_hashes.push_back(m.bed_hash);
    admitted.grain_steps += MaxParticleSteps(m.run, prepares_bed, false);
    admitted.members.push_back(std::move(m));
  }
  if (admitted.grain_steps > limits.max_grain_steps) {
    throw StudyError("study", "study: its estimated cost of " +
                                  crater::format_spec_number(admitted.grain_steps) +
                                  " grain-steps (" + std::to_string(admitted.members.size()) +
                                  " members, " + std::to_string(admitted.bed_hashes.size()) +
                                  " beds) exceeds the limit of " +
                                  crater::format_spec_number(limits.max_grain_steps) +
                                  " per study for user " + limits.user);
  }
  return admitted;
}

}  // namespace craterd
