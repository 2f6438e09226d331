#include "crater/model/scaling/crater_size_laws.hpp"

#include <cmath>

namespace crater::scaling {

namespace {

// Uehara's group ρ_p/(ρ μ_rep²), which both of its laws carry to a power.
double uehara_group(double projectile_density, double grain_density, double repose_friction) {
  return projectile_density / grain_density / (repose_friction * repose_friction);
}

}  // namespace

// The operation order is the auto-sizing's (before the laws moved here),
// so that its container sizes are unchanged to the last bit.
double uehara_diameter(double projectile_density, double grain_density, double repose_friction,
                       double diameter, double total_drop) {
  const double group = uehara_group(projectile_density, grain_density, repose_friction);
  return 0.90 * std::pow(group, 0.25) * std::pow(diameter, 0.75) * std::pow(total_drop, 0.25);
}

double uehara_depth(double projectile_density, double grain_density, double repose_friction,
                    double diameter, double total_drop) {
  const double group = uehara_group(projectile_density, grain_density, repose_friction);
  return 0.14 * std::sqrt(group) * std::pow(diameter, 2.0 / 3.0) * std::cbrt(total_drop);
}

SeguinConstants SeguinConstants::lower_limits() const {
  SeguinConstants c = *this;
  c.prefactor -= prefactor_sigma;
  c.density_exponent -= density_exponent_sigma;
  c.drop_exponent -= drop_exponent_sigma;
  return c;
}

double seguin_depth(double projectile_density, double grain_density, double diameter,
                    double total_drop, const SeguinConstants& c) {
  return diameter * c.prefactor * std::pow(projectile_density / grain_density, c.density_exponent) *
         std::pow(total_drop / diameter, c.drop_exponent);
}

double collapse_variable(double diameter, double total_drop) {
  return std::pow(diameter, 2.0 / 3.0) * std::cbrt(total_drop);
}

double collapsed_depth(double depth, double packing_fraction, double n) {
  return depth * std::pow(packing_fraction, n);
}

}  // namespace crater::scaling
