// A study admitted as a whole before any member is queued: every member's spec passes the
// solver's own admission (crater::scene_from_json, crater::resolve), a refused field is traced back
// to the axis (or replica) that set it, and the study's cost (grain-steps of every member, each
// distinct bed prepared once) is held against the caller's limits.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "crater/run_plan.hpp"
#include "crater/v1/study.pb.h"
#include "server/studies/study_expansion.hpp"

namespace craterd {

struct StudyLimits {
  std::string user;
  int max_members = 0;
  std::int64_t max_grains_per_job = 0;
  double max_grain_steps = 0;  // the whole study's estimated cost
  std::int32_t max_spec_bytes = 0;
};

struct AdmittedMember {
  MemberPlan plan;
  crater::RunPlan run;  // what the solver will run for the member
  std::int64_t grains = 0;
  std::string bed_hash;
  std::uint64_t seed = 0;
  double impact_x = 0.0, impact_z = 0.0;
};

struct AdmittedStudy {
  std::vector<std::string> axis_names;
  int points = 0;
  int replicas = 0;
  std::vector<AdmittedMember> members;
  std::vector<std::string> bed_hashes;  // distinct, in member order
  double grain_steps = 0.0;
};

// Throws StudyError whose message starts with the study field and, for a refused member spec,
// names the axis, its value and the spec field: "study.axes[0] (projectile.drop_height) value
// 1e9: projectile.drop_height: must be in [0, 50968.4] m ..., got 1e+09".
AdmittedStudy AdmitStudy(const crater::v1::StudyDefinition& study, const StudyLimits& limits);

}  // namespace craterd
