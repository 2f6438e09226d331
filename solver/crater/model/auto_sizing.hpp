// Container and bed sized from the expected crater, and the warning when a user's container is
// too small for the impact (issue 6). The correlations are in scaling/.
#pragma once

#include <string>
#include <vector>

#include "crater/model/scaling/expected_crater.hpp"
#include "crater/state/scene_config.hpp"

namespace crater {

// Solid fraction assumed for a settled bed when estimating its depth before it exists.
inline constexpr double kAssumedSettledFraction = 0.6;

struct SizingAdvice {
  ExpectedCrater crater;
  double container_diameter = 0.0;    // recommended: diameter_margin × D_c
  double bed_depth = 0.0;             // recommended: δ + depth_margin × D_p
  double estimated_bed_depth = 0.0;   // of the scene as given (its grains at φ = 0.6)
  std::vector<std::string> warnings;  // the container is narrower or shallower than advised
};

// Depth of the settled bed the scene's grains would make in its container.
double estimated_bed_depth(const SceneConfig& scene);

SizingAdvice advise_container(const SceneConfig& scene);

// Sets the container diameter and scales every size class's count so that the bed has the
// advised diameter and depth (at least one grain per class).
void apply_sizing(SceneConfig& scene, const SizingAdvice& advice);

}  // namespace crater
