#include "server/studies/study_expansion.hpp"

#include <google/protobuf/util/json_util.h>

#include <set>

#include "crater/spec/field_suggestion.hpp"
#include "crater/v1/scene.pb.h"

namespace craterd {
namespace {

namespace pb = google::protobuf;
using crater::v1::StudyAxis;
using crater::v1::StudyDefinition;

std::string Axis(int i) { return "study.axes[" + std::to_string(i) + "]"; }

std::string JsonOf(const pb::Message& message) {
  std::string text;
  pb::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  (void)pb::util::MessageToJsonString(message, &text, options);
  return text;
}

std::vector<std::string> Split(const std::string& path) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = path.find('.', start);
    parts.push_back(path.substr(start, dot - start));
    if (dot == std::string::npos) return parts;
    start = dot + 1;
  }
}

// The fields a path walks through, root first; accepts snake_case and lowerCamel names.
std::vector<const pb::FieldDescriptor*> ResolvePath(const std::string& path,
                                                    const std::string& field) {
  if (path.empty())
    throw StudyError(field,
                     field + ": required (a SceneSpec field such as projectile.drop_height)");
  const pb::Descriptor* message = crater::v1::SceneSpec::descriptor();
  std::vector<const pb::FieldDescriptor*> fields;
  for (const std::string& part : Split(path)) {
    if (message == nullptr) {
      throw StudyError(field, field + ": \"" + path + "\" goes past the scalar or list field " +
                                  fields.back()->name());
    }
    const pb::FieldDescriptor* f = message->FindFieldByName(part);
    if (f == nullptr) f = message->FindFieldByCamelcaseName(part);
    if (f == nullptr) {
      throw StudyError(
          field, field + ": \"" + path + "\" names no SceneSpec field: " + message->full_name() +
                     " has no field \"" + part + "\"" + crater::did_you_mean(*message, part));
    }
    fields.push_back(f);
    message = f->is_repeated() || f->type() != pb::FieldDescriptor::TYPE_MESSAGE
                  ? nullptr
                  : f->message_type();
  }
  return fields;
}

// Sets the field at `fields` of the spec held in `root`, replacing a value the base gave under
// either of its JSON names so that the spec never carries the field twice.
void SetAt(pb::Struct& root, const std::vector<const pb::FieldDescriptor*>& fields,
           const pb::Value& value) {
  pb::Struct* level = &root;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    auto& map = *level->mutable_fields();
    std::string key = fields[i]->name();
    if (!map.count(key) && map.count(fields[i]->json_name())) key = fields[i]->json_name();
    if (i + 1 == fields.size()) {
      map[key] = value;
      return;
    }
    pb::Value& next = map[key];
    if (!next.has_struct_value()) next.mutable_struct_value();
    level = next.mutable_struct_value();
  }
}

std::string Joined(const std::vector<const pb::FieldDescriptor*>& fields) {
  std::string path;
  for (const auto* f : fields) path += (path.empty() ? "" : ".") + f->name();
  return path;
}

// Axes grouped into grid dimensions: a zip group is one dimension, every other axis its own.
std::vector<std::vector<int>> Dimensions(const StudyDefinition& study) {
  std::vector<std::vector<int>> dims;
  std::map<std::string, std::size_t> zip_dim;
  for (int i = 0; i < study.axes_size(); ++i) {
    const std::string& zip = study.axes(i).zip();
    if (zip.empty() || !zip_dim.count(zip)) {
      if (!zip.empty()) zip_dim[zip] = dims.size();
      dims.push_back({i});
    } else {
      dims[zip_dim[zip]].push_back(i);
    }
  }
  return dims;
}

int AxisLength(const StudyAxis& axis) {
  return axis.cases_size() > 0 ? axis.cases_size() : axis.values_size();
}

void CheckAxis(const StudyAxis& axis, int i) {
  if (axis.cases_size() > 0 && (!axis.path().empty() || axis.values_size() > 0)) {
    throw StudyError(Axis(i), Axis(i) + ": give either path and values or cases, not both");
  }
  if (AxisLength(axis) == 0) {
    throw StudyError(Axis(i), Axis(i) + ": is empty (an axis needs at least one value or case)");
  }
  if (axis.cases_size() == 0) ResolvePath(axis.path(), Axis(i) + ".path");
  for (int c = 0; c < axis.cases_size(); ++c) {
    const std::string field = Axis(i) + ".cases[" + std::to_string(c) + "]";
    if (axis.cases(c).label().empty())
      throw StudyError(field + ".label", field + ".label: required");
    for (const auto& [path, value] : axis.cases(c).set().fields())
      ResolvePath(path, field + ".set." + path);
  }
}

std::vector<std::string> AxisNames(const StudyDefinition& study) {
  std::vector<std::string> names;
  std::set<std::string> seen;
  for (int i = 0; i < study.axes_size(); ++i) {
    const StudyAxis& axis = study.axes(i);
    std::string name = !axis.name().empty() ? axis.name()
                       : axis.cases_size() > 0
                           ? "case"
                           : Joined(ResolvePath(axis.path(), Axis(i) + ".path"));
    if (!seen.insert(name).second) {
      throw StudyError(Axis(i) + ".name",
                       Axis(i) + ".name: \"" + name +
                           "\" names an earlier axis too; give each axis its own name");
    }
    names.push_back(name);
  }
  return names;
}

void CheckZips(const StudyDefinition& study, const std::vector<std::vector<int>>& dims) {
  for (const auto& dim : dims) {
    for (const int i : dim) {
      if (AxisLength(study.axes(i)) != AxisLength(study.axes(dim[0]))) {
        throw StudyError(Axis(i) + ".zip",
                         Axis(i) + ".zip: \"" + study.axes(i).zip() + "\" pairs " +
                             std::to_string(AxisLength(study.axes(i))) + " values with " +
                             std::to_string(AxisLength(study.axes(dim[0]))) + " of " +
                             Axis(dim[0]) + "; zipped axes need the same length");
      }
    }
  }
}

// Applies step `k` of axis i to the spec and records what it set.
void ApplyAxis(const StudyDefinition& study, int i, int k, const std::string& name,
               pb::Struct& spec, MemberPlan& member) {
  const StudyAxis& axis = study.axes(i);
  if (axis.cases_size() == 0) {
    const auto fields = ResolvePath(axis.path(), Axis(i) + ".path");
    SetAt(spec, fields, axis.values(k));
    const std::string text = JsonOf(axis.values(k));
    member.parameters[name] = text;
    member.settings.push_back({i, Joined(fields), text});
    return;
  }
  const auto& c = axis.cases(k);
  member.parameters[name] = c.label();
  for (const auto& [path, value] : c.set().fields()) {
    const auto fields =
        ResolvePath(path, Axis(i) + ".cases[" + std::to_string(k) + "].set." + path);
    SetAt(spec, fields, value);
    member.settings.push_back({i, Joined(fields), JsonOf(value)});
  }
}

}  // namespace

std::string CanonicalSpecPath(const std::string& path, const std::string& field) {
  return Joined(ResolvePath(path, field));
}

namespace {

// The seeds of the replicas: replicas.seeds, or count seeds from the base's bed.seed (default 1).
std::vector<std::uint64_t> ReplicaSeeds(const StudyDefinition& study) {
  const crater::v1::Replicas& r = study.replicas();
  if (r.count() < 0) {
    throw StudyError("study.replicas.count", "study.replicas.count: must not be negative, got " +
                                                 std::to_string(r.count()));
  }
  if (r.count() > 0 && r.seeds_size() > 0) {
    throw StudyError("study.replicas.count",
                     "study.replicas.count: give either count or seeds, not both");
  }
  std::vector<std::uint64_t> seeds(r.seeds().begin(), r.seeds().end());
  std::uint64_t first = 1;
  const auto& base = study.base().fields();
  if (const auto bed = base.find("bed"); bed != base.end() && bed->second.has_struct_value()) {
    const auto& f = bed->second.struct_value().fields();
    if (const auto seed = f.find("seed"); seed != f.end() && seed->second.has_number_value()) {
      first = static_cast<std::uint64_t>(seed->second.number_value());
    }
  }
  for (int i = 0; i < r.count(); ++i) seeds.push_back(first + static_cast<std::uint64_t>(i));
  return seeds;
}

struct Grid {
  std::vector<std::vector<int>> dims;
  std::vector<std::uint64_t> seeds;
  int impact_points = 0;
};

// Member (p, rep): every dimension's step of point p (the last dimension varies fastest), then
// replica rep's seed (rep / impact points) and impact point (rep % impact points).
MemberPlan BuildMember(const StudyDefinition& study, const StudyPlan& plan, const Grid& grid, int p,
                       int rep) {
  MemberPlan member;
  member.point = p;
  member.replica = rep;
  pb::Struct spec = study.base();
  int rest = p;
  for (std::size_t d = grid.dims.size(); d-- > 0;) {
    const int length = AxisLength(study.axes(grid.dims[d][0]));
    for (const int i : grid.dims[d]) {
      ApplyAxis(study, i, rest % length, plan.axis_names[static_cast<std::size_t>(i)], spec,
                member);
    }
    rest /= length;
  }
  const int n_points = std::max(1, grid.impact_points);
  if (!grid.seeds.empty()) {
    pb::Value seed;
    seed.set_number_value(
        static_cast<double>(grid.seeds[static_cast<std::size_t>(rep / n_points)]));
    SetAt(spec, ResolvePath("bed.seed", "study.replicas.seeds"), seed);
  }
  if (grid.impact_points > 0) {
    pb::Value point;
    (void)pb::util::JsonStringToMessage(JsonOf(study.replicas().impact_points(rep % n_points)),
                                        &point);
    SetAt(spec, ResolvePath("projectile.impact_point", "study.replicas.impact_points"), point);
  }
  member.spec_json = JsonOf(spec);
  return member;
}

}  // namespace

StudyPlan ExpandStudy(const StudyDefinition& study, int max_members) {
  if (study.base().fields().empty()) {
    throw StudyError("study.base", "study.base: required (the SceneSpec every member starts from)");
  }
  for (int i = 0; i < study.axes_size(); ++i) CheckAxis(study.axes(i), i);
  Grid grid{Dimensions(study), ReplicaSeeds(study), study.replicas().impact_points_size()};
  CheckZips(study, grid.dims);
  StudyPlan plan;
  plan.axis_names = AxisNames(study);
  std::int64_t points = 1;
  for (const auto& dim : grid.dims) points *= AxisLength(study.axes(dim[0]));
  const std::int64_t replicas =
      std::max<std::int64_t>(1, static_cast<std::int64_t>(grid.seeds.size())) *
      std::max(1, grid.impact_points);
  if (points * replicas > max_members) {
    throw StudyError("study", "study: " + std::to_string(points * replicas) + " members (" +
                                  std::to_string(points) + " points x " + std::to_string(replicas) +
                                  " replicas) exceed the limit of " + std::to_string(max_members) +
                                  " members per study");
  }
  plan.points = static_cast<int>(points);
  plan.replicas = static_cast<int>(replicas);
  for (int p = 0; p < plan.points; ++p) {
    for (int rep = 0; rep < plan.replicas; ++rep)
      plan.members.push_back(BuildMember(study, plan, grid, p, rep));
  }
  return plan;
}

}  // namespace craterd
