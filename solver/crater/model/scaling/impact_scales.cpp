#include "crater/model/scaling/impact_scales.hpp"

#include <cmath>
#include <numbers>

namespace crater::scaling {

double sphere_mass(double density, double diameter) {
  // Written as the auto-sizing always computed it, so that its numbers stay bit for bit.
  return density * std::numbers::pi * std::pow(diameter, 3) / 6.0;
}

double free_fall_speed(double drop_height, double gravity) {
  return std::sqrt(2.0 * gravity * drop_height);
}

double inverse_froude(double diameter, double impact_speed, double gravity) {
  return gravity * diameter / (impact_speed * impact_speed);
}

double goldman_umbanhowar_time(double projectile_density, double grain_density, double diameter,
                               double gravity) {
  return std::pow(projectile_density / grain_density, 0.25) * std::sqrt(diameter / (2.0 * gravity));
}

}  // namespace crater::scaling
