#include "crater/model/scaling/katsuragi_durian.hpp"

#include <cmath>

#include "crater/model/scaling/impact_scales.hpp"
#include "crater/model/scaling/lambert_w.hpp"

namespace crater::scaling {

// The operation order is the auto-sizing's (before the laws moved here),
// so that its container sizes are unchanged to the last bit.
KatsuragiConstants katsuragi_constants(double projectile_density, double grain_density,
                                       double repose_friction, double diameter, double gravity) {
  const double density_ratio = projectile_density / grain_density;
  const double mass = sphere_mass(projectile_density, diameter);
  KatsuragiConstants k;
  k.d1 = diameter * 0.25 / repose_friction * density_ratio;
  k.kappa = 12.0 * repose_friction / std::sqrt(density_ratio) * mass * gravity / diameter;
  return k;
}

double katsuragi_xi(double mass, double d1) { return mass / d1; }

double katsuragi_depth(double mass, const KatsuragiConstants& k, double impact_speed,
                       double gravity) {
  const double a = 2.0 * mass * gravity / (k.kappa * k.d1);
  const double v2 = impact_speed * impact_speed;
  const double arg = (2.0 * mass * v2 - 2.0 * mass * gravity * k.d1 - k.kappa * k.d1 * k.d1) /
                     (k.kappa * k.d1 * k.d1 * std::exp(1.0 + a));
  return 0.5 * k.d1 * (1.0 + a + lambert_w0(arg));
}

double katsuragi_drag(double mass, const KatsuragiConstants& k, double speed, double depth) {
  return mass * speed * speed / k.d1 + k.kappa * depth;
}

double katsuragi_inertial_acceleration(double d1, double speed) { return speed * speed / d1; }

double inertial_acceleration(double acceleration, double depth, double kappa, double mass,
                             double gravity) {
  return acceleration + gravity - kappa / mass * depth;
}

}  // namespace crater::scaling
