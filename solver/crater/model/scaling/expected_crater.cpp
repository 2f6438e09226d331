#include "crater/model/scaling/expected_crater.hpp"

#include "crater/model/scaling/crater_size_laws.hpp"
#include "crater/model/scaling/impact_scales.hpp"
#include "crater/model/scaling/katsuragi_durian.hpp"

namespace crater {

ExpectedCrater expected_crater(const ImpactCorrelationInput& in) {
  using namespace scaling;
  const double mass = sphere_mass(in.projectile_density, in.projectile_diameter);
  const KatsuragiConstants k =
      katsuragi_constants(in.projectile_density, in.grain_density, in.repose_friction,
                          in.projectile_diameter, in.gravity);
  ExpectedCrater c;
  c.depth_katsuragi = katsuragi_depth(mass, k, in.impact_speed, in.gravity);
  // H = h + δ_Katsuragi, as PHYSICS.md's worked values.
  c.total_drop = in.drop_height + c.depth_katsuragi;
  c.depth_uehara = uehara_depth(in.projectile_density, in.grain_density, in.repose_friction,
                                in.projectile_diameter, c.total_drop);
  c.diameter_uehara = uehara_diameter(in.projectile_density, in.grain_density, in.repose_friction,
                                      in.projectile_diameter, c.total_drop);
  return c;
}

}  // namespace crater
