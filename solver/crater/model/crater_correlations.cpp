#include "crater/model/crater_correlations.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace crater {

// Halley's iteration, started from the branch-point expansion below 0 and from Winitzki's
// approximation above it.
double lambert_w0(double x) {
  const double branch = -1.0 / std::numbers::e;
  if (!(x >= branch)) throw std::domain_error("lambert_w0: argument below -1/e");
  double w;
  if (x < 0.0) {
    w = std::sqrt(2.0 * (1.0 + std::numbers::e * x)) - 1.0;
  } else {
    const double l = std::log1p(x);
    w = l * (1.0 - std::log1p(l) / (2.0 + l));
  }
  for (int k = 0; k < 60; ++k) {
    const double e = std::exp(w);
    const double f = w * e - x;
    if (f == 0.0 || w <= -1.0) break;
    const double step = f / (e * (w + 1.0) - (w + 2.0) * f / (2.0 * w + 2.0));
    w -= step;
    if (std::abs(step) <= 1e-15 * (1.0 + std::abs(w))) break;
  }
  return w;
}

ExpectedCrater expected_crater(const ImpactCorrelationInput& in) {
  const double mu = in.repose_friction;
  const double density_ratio = in.projectile_density / in.grain_density;
  const double mass =
      in.projectile_density * std::numbers::pi * std::pow(in.projectile_diameter, 3) / 6.0;
  // Katsuragi & Durian with the paper's μ-scaled constants: d₁/D_p = (0.25/μ)(ρ_p/ρ) and
  // κ D_p/(m_p g) = 12 μ (ρ/ρ_p)^{1/2}.
  const double d1 = in.projectile_diameter * 0.25 / mu * density_ratio;
  const double kappa =
      12.0 * mu / std::sqrt(density_ratio) * mass * in.gravity / in.projectile_diameter;
  const double a = 2.0 * mass * in.gravity / (kappa * d1);
  const double v2 = in.impact_speed * in.impact_speed;
  const double arg = (2.0 * mass * v2 - 2.0 * mass * in.gravity * d1 - kappa * d1 * d1) /
                     (kappa * d1 * d1 * std::exp(1.0 + a));
  ExpectedCrater c;
  c.depth_katsuragi = 0.5 * d1 * (1.0 + a + lambert_w0(arg));
  c.total_drop = in.drop_height + c.depth_katsuragi;
  const double group = density_ratio / (mu * mu);
  c.depth_uehara = 0.14 * std::sqrt(group) * std::pow(in.projectile_diameter, 2.0 / 3.0) *
                   std::cbrt(c.total_drop);
  c.diameter_uehara = 0.90 * std::pow(group, 0.25) * std::pow(in.projectile_diameter, 0.75) *
                      std::pow(c.total_drop, 0.25);
  return c;
}

}  // namespace crater
