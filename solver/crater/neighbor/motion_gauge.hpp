// How far the owned grains moved since the neighbour list was built, gauged one grain at a time
// so that the check can ride on another sweep over the grains (the first half kick's,
// velocity_verlet.hpp) instead of streaming the positions once more (issue 29; docs/
// performance.md, "Where the misses fall": the check alone missed 0.75 lines per particle-step
// in the 1 MiB L2). A pair the list lacks can touch only after one of its grains moved more
// than half its own skin.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "crater/core/vec3.hpp"

namespace crater {

// The largest displacement, and whether a grain moved more than half its own skin.
struct ListMotion {
  double max_move = 0.0;
  bool skin_used_up = false;
};

class MotionGauge {
 public:
  // reference: the owned grains' positions at the build; hot: the thick-skin flags (may be
  // shorter than the grains, or empty). A list never built for these grains reads as used up.
  MotionGauge(const std::vector<Vec3>& reference, const std::vector<std::uint8_t>& hot, double skin,
              double hot_skin, std::size_t owned)
      : reference_(reference.data()),
        hot_(hot.data()),
        hot_count_(hot.size()),
        skin_(skin),
        hot_skin_(hot_skin),
        built_(reference.size() == owned) {}

  void see(std::size_t i, const Vec3& position) {
    if (!built_) return;
    const double d2 = (position - reference_[i]).squaredNorm();
    double& largest = i < hot_count_ && hot_[i] ? hot_sq_ : plain_sq_;
    largest = std::max(largest, d2);
  }

  // Compared as 2 |dx| > skin, separately for the plain and the hot grains.
  ListMotion motion() const {
    if (!built_) return {skin_ + 1.0, true};
    const double plain = std::sqrt(plain_sq_), hot = std::sqrt(hot_sq_);
    return {std::max(plain, hot), 2.0 * plain > skin_ || 2.0 * hot > hot_skin_};
  }

 private:
  const Vec3* reference_;
  const std::uint8_t* hot_;
  std::size_t hot_count_;
  double skin_, hot_skin_;
  bool built_;
  double plain_sq_ = 0.0, hot_sq_ = 0.0;
};

}  // namespace crater
