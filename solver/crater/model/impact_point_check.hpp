// The impact point against the expected crater: a crater whose rim would reach the wall
// measures the wall, not the impact, so such a point is refused at submission.
#pragma once

#include "crater/state/scene_config.hpp"

namespace crater {

// Throws SpecError("projectile.impact_point", ...) when the point lies farther from the axis
// than the container radius minus half the expected crater diameter (Uehara's D_c, or the
// projectile radius when larger). The centre is always accepted: a container narrower than the
// crater is only a warning of the auto-sizing advice.
void check_impact_point(const SceneConfig& scene);

}  // namespace crater
