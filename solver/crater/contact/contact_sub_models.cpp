#include "crater/contact/contact_sub_models.hpp"

#include <array>
#include <utility>

namespace crater {
namespace {

constexpr std::array<std::pair<RollingModel, std::string_view>, 5> kRollingNames{{
    {RollingModel::kEpsd2, "epsd2"},
    {RollingModel::kEpsd, "epsd"},
    {RollingModel::kEpsd3, "epsd3"},
    {RollingModel::kAngleSpring, "angle_spring"},
    {RollingModel::kNone, "none"},
}};

constexpr std::array<std::pair<TangentialModel, std::string_view>, 2> kTangentialNames{{
    {TangentialModel::kLiggghtsHistory, "liggghts"},
    {TangentialModel::kCappedSpringDashpot, "lammps"},
}};

template <typename Table, typename Model>
std::string_view name_in(const Table& table, Model m) {
  for (const auto& [model, name] : table) {
    if (model == m) return name;
  }
  return "?";
}

template <typename Model, typename Table>
std::optional<Model> model_in(const Table& table, std::string_view wanted) {
  for (const auto& [model, name] : table) {
    if (name == wanted) return model;
  }
  return std::nullopt;
}

template <typename Table>
std::string names_in(const Table& table) {
  std::string out;
  for (const auto& entry : table) {
    if (!out.empty()) out += ", ";
    out += entry.second;
  }
  return out;
}

}  // namespace

std::string_view rolling_model_name(RollingModel m) { return name_in(kRollingNames, m); }
std::string_view tangential_model_name(TangentialModel m) { return name_in(kTangentialNames, m); }

std::optional<RollingModel> rolling_model_from_name(std::string_view name) {
  return model_in<RollingModel>(kRollingNames, name);
}

std::optional<TangentialModel> tangential_model_from_name(std::string_view name) {
  return model_in<TangentialModel>(kTangentialNames, name);
}

std::string rolling_model_names() { return names_in(kRollingNames); }
std::string tangential_model_names() { return names_in(kTangentialNames); }

}  // namespace crater
