// A study definition (proto/crater/v1/study.proto) expanded into its members' specs: axes as a
// grid (zip groups advancing together), case axes setting several fields, replicas (seeds and
// impact points) repeating every point. Structure only: each member's spec is validated by
// study_admission.hpp, which names the axis that set a refused field.
#pragma once

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "crater/v1/study.pb.h"

namespace craterd {

// A study that cannot be expanded or admitted. what() starts with field(), e.g.
// "study.axes[1].path: ..." or "study: 12 members ...".
class StudyError : public std::invalid_argument {
 public:
  StudyError(std::string field, const std::string& message)
      : std::invalid_argument(message), field_(std::move(field)) {}
  const std::string& field() const noexcept { return field_; }

 private:
  std::string field_;
};

// What one axis set for one member, so that a refused field can be traced to its axis.
struct AxisSetting {
  int axis = 0;            // index into StudyDefinition.axes
  std::string path;        // canonical snake_case path of the field
  std::string value_json;  // the value, as JSON text
};

struct MemberPlan {
  int point = 0;
  int replica = 0;
  std::map<std::string, std::string> parameters;  // axis name → value JSON text or case label
  std::vector<AxisSetting> settings;
  std::string spec_json;
};

struct StudyPlan {
  std::vector<std::string> axis_names;
  int points = 0;
  int replicas = 0;
  std::vector<MemberPlan> members;  // point-major: index = point × replicas + replica
};

// The SceneSpec field a dotted path names, as its canonical snake_case path; throws StudyError
// for `field` when a component names no field (or the path walks through a scalar or list).
std::string CanonicalSpecPath(const std::string& path, const std::string& field);

// Throws StudyError for the first structural problem: no base, an empty axis, an unknown
// path, a zip of unequal lengths, duplicate axis names, or more than max_members members.
StudyPlan ExpandStudy(const crater::v1::StudyDefinition& study, int max_members);

}  // namespace craterd
