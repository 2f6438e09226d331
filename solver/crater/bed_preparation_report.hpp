// What a bed preparation reports (bed_preparation.hpp), apart from the preparation itself so
// that its steps (bed_stepper.hpp) can fill it in without including the preparation.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace crater {

struct BedPreparationReport {
  double settle_time = 0.0;  // simulated s until the settle criterion held
  bool settled = false;      // false if max_settle_time ran out first
  double trim_height = 0.0;  // y (before the shift) above which grains were deleted
  std::int64_t trimmed_grains = 0;
  std::int64_t steps = 0;
  double wall_seconds = 0.0;
  std::vector<std::string> warnings;
};

}  // namespace crater
