#include "crater/model/scaling/scaling_c_api.h"

#include <limits>
#include <stdexcept>

#include "crater/model/scaling/crater_size_laws.hpp"
#include "crater/model/scaling/expected_crater.hpp"
#include "crater/model/scaling/impact_scales.hpp"
#include "crater/model/scaling/katsuragi_durian.hpp"
#include "crater/model/scaling/lambert_w.hpp"

using namespace crater::scaling;

namespace {

// No C++ exception may cross the C ABI (ctypes would abort the interpreter).
template <class F>
double or_nan(F f) {
  try {
    return f();
  } catch (const std::domain_error&) {
    return std::numeric_limits<double>::quiet_NaN();
  }
}

// d₁ needs no gravity, but katsuragi_constants computes both together.
constexpr double kAnyGravity = 9.81;

KatsuragiConstants constants(double d1, double kappa) { return KatsuragiConstants{d1, kappa}; }

}  // namespace

extern "C" {

int crater_scaling_abi_version(void) { return CRATER_SCALING_ABI_VERSION; }

double crater_lambert_w0(double x) {
  return or_nan([&] { return lambert_w0(x); });
}

double crater_sphere_mass(double density, double diameter) {
  return sphere_mass(density, diameter);
}

double crater_free_fall_speed(double drop_height, double gravity) {
  return free_fall_speed(drop_height, gravity);
}

double crater_inverse_froude(double diameter, double impact_speed, double gravity) {
  return inverse_froude(diameter, impact_speed, gravity);
}

double crater_goldman_umbanhowar_time(double projectile_density, double grain_density,
                                      double diameter, double gravity) {
  return goldman_umbanhowar_time(projectile_density, grain_density, diameter, gravity);
}

double crater_uehara_diameter(double projectile_density, double grain_density,
                              double repose_friction, double diameter, double total_drop) {
  return uehara_diameter(projectile_density, grain_density, repose_friction, diameter, total_drop);
}

double crater_uehara_depth(double projectile_density, double grain_density, double repose_friction,
                           double diameter, double total_drop) {
  return uehara_depth(projectile_density, grain_density, repose_friction, diameter, total_drop);
}

void crater_seguin_constants(double* out) {
  const SeguinConstants c;
  const double values[6] = {c.prefactor,        c.prefactor_sigma,
                            c.density_exponent, c.density_exponent_sigma,
                            c.drop_exponent,    c.drop_exponent_sigma};
  for (int i = 0; i < 6; ++i) out[i] = values[i];
}

double crater_seguin_depth(double projectile_density, double grain_density, double diameter,
                           double total_drop, double prefactor, double density_exponent,
                           double drop_exponent) {
  SeguinConstants c;
  c.prefactor = prefactor;
  c.density_exponent = density_exponent;
  c.drop_exponent = drop_exponent;
  return seguin_depth(projectile_density, grain_density, diameter, total_drop, c);
}

double crater_collapse_variable(double diameter, double total_drop) {
  return collapse_variable(diameter, total_drop);
}

double crater_collapsed_depth(double depth, double packing_fraction, double n) {
  return collapsed_depth(depth, packing_fraction, n);
}

double crater_katsuragi_d1(double projectile_density, double grain_density, double repose_friction,
                           double diameter) {
  return katsuragi_constants(projectile_density, grain_density, repose_friction, diameter,
                             kAnyGravity)
      .d1;
}

double crater_katsuragi_kappa(double projectile_density, double grain_density,
                              double repose_friction, double diameter, double gravity) {
  return katsuragi_constants(projectile_density, grain_density, repose_friction, diameter, gravity)
      .kappa;
}

double crater_katsuragi_xi(double mass, double d1) { return katsuragi_xi(mass, d1); }

double crater_katsuragi_depth(double mass, double d1, double kappa, double impact_speed,
                              double gravity) {
  return or_nan([&] { return katsuragi_depth(mass, constants(d1, kappa), impact_speed, gravity); });
}

double crater_katsuragi_drag(double mass, double d1, double kappa, double speed, double depth) {
  return katsuragi_drag(mass, constants(d1, kappa), speed, depth);
}

double crater_katsuragi_inertial_acceleration(double d1, double speed) {
  return katsuragi_inertial_acceleration(d1, speed);
}

double crater_inertial_acceleration(double acceleration, double depth, double kappa, double mass,
                                    double gravity) {
  return inertial_acceleration(acceleration, depth, kappa, mass, gravity);
}

int crater_expected_crater(double projectile_diameter, double projectile_density,
                           double grain_density, double repose_friction, double drop_height,
                           double impact_speed, double gravity, double* out) {
  crater::ImpactCorrelationInput in;
  in.projectile_diameter = projectile_diameter;
  in.projectile_density = projectile_density;
  in.grain_density = grain_density;
  in.repose_friction = repose_friction;
  in.drop_height = drop_height;
  in.impact_speed = impact_speed;
  in.gravity = gravity;
  try {
    const crater::ExpectedCrater c = crater::expected_crater(in);
    const double values[4] = {c.depth_katsuragi, c.depth_uehara, c.diameter_uehara, c.total_drop};
    for (int i = 0; i < 4; ++i) out[i] = values[i];
    return 0;
  } catch (const std::domain_error&) {
    for (int i = 0; i < 4; ++i) out[i] = std::numeric_limits<double>::quiet_NaN();
    return -1;
  }
}

}  // extern "C"
