// Admission rules for a SceneConfig: physically sensible ranges for every field, so that a bad
// spec is refused at submission with a message naming the field instead of failing (or
// producing garbage) hours into a run. Plain C++ so that the solver and the server share it.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>

#include "crater/state/scene_config.hpp"

namespace crater {

// A scene spec that cannot be run. field() is the dotted path of the offending field in the
// JSON spec (e.g. "projectile.diameter", "size_distribution[2].count"), or "" when the spec as
// a whole is unreadable; what() is the complete message, which starts with that path.
class SpecError : public std::invalid_argument {
 public:
  SpecError(std::string field, const std::string& message)
      : std::invalid_argument(message), field_(std::move(field)) {}

  const std::string& field() const noexcept { return field_; }

 private:
  std::string field_;
};

// Largest bed the service accepts (grains before trimming).
inline constexpr std::int64_t kMaxSceneGrains = 50'000'000;

// Throws SpecError for the first field (in spec order, dependencies first) that is out of range,
// e.g. "projectile.diameter: must be in (0, 0.125) m (smaller than container.diameter), got 0.2".
void validate_scene(const SceneConfig& config);

// A double as its shortest round-trip decimal ("0.2", "1e+13"), as the messages print it.
std::string format_spec_number(double value);

}  // namespace crater
