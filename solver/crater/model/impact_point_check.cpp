#include "crater/model/impact_point_check.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "crater/admission/scene_validation.hpp"
#include "crater/model/auto_sizing.hpp"

namespace crater {

void check_impact_point(const SceneConfig& scene) {
  const double offset = std::hypot(scene.projectile.impact_x, scene.projectile.impact_z);
  if (offset == 0.0) return;
  const double crater_diameter = advise_container(scene).crater.diameter_uehara;
  const double radius = 0.5 * scene.container.diameter;
  const double allowed =
      std::max(0.0, radius - 0.5 * std::max(crater_diameter, scene.projectile.diameter));
  // A relative slack, so that a point computed as exactly the limit is not refused by rounding.
  if (offset <= allowed * (1.0 + 1e-9)) return;
  throw SpecError(
      "projectile.impact_point",
      "projectile.impact_point: must lie at most " + format_spec_number(allowed) +
          " m from the container's axis (container radius " + format_spec_number(radius) +
          " m minus half the expected crater diameter " + format_spec_number(crater_diameter) +
          " m, Uehara et al. 2003), got |(x, z)| = " + format_spec_number(offset) + " m");
}

}  // namespace crater
