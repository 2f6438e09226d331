#include "crater/admission/time_step.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

#include "crater/contact/contact_parameters.hpp"

namespace crater {

double rayleigh_time(double radius, const Material& m) {
  const double shear_modulus = m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio));
  return M_PI * radius * std::sqrt(m.density / shear_modulus) / (0.1631 * m.poisson_ratio + 0.8766);
}

double hertz_contact_time(double m_c, double r_c, double e_c, double speed) {
  return 2.87 * std::pow(m_c * m_c / (r_c * e_c * e_c * speed), 0.2);
}

namespace {

// The step of `n` (its time_step, or its rayleigh_fraction of T_R) checked against T_R and
// against the shortest collision that can happen, `hertz` s long (`collision` names it in the
// messages, `field` the setting to change).
TimeStepChoice checked_step(const Numerics& n, const char* field, TimeStepChoice c, double hertz,
                            const char* collision) {
  c.time_step = n.time_step > 0.0 ? n.time_step : n.rayleigh_fraction * c.rayleigh_time;
  const double fraction = c.time_step / c.rayleigh_time;
  const double steps_per_collision = hertz / c.time_step;
  std::ostringstream why;
  if (fraction > kMaxRayleighFraction || steps_per_collision < kMinStepsPerCollision) {
    why << field << ": " << c.time_step << " s is beyond the stable limit: it is " << fraction
        << " of the Rayleigh time " << c.rayleigh_time << " s (limit " << kMaxRayleighFraction
        << ") and resolves " << collision << " in " << steps_per_collision
        << " steps (need at least " << kMinStepsPerCollision << "); use at most "
        << std::min(kMaxRayleighFraction * c.rayleigh_time, hertz / kMinStepsPerCollision) << " s";
    throw UnstableTimeStep(why.str());
  }
  if (fraction > kWarnRayleighFraction) {
    why << "time step is " << fraction
        << " of the Rayleigh time (recommended <= " << kWarnRayleighFraction << ")";
    c.warnings.push_back(why.str());
  }
  if (steps_per_collision < kWarnStepsPerCollision) {
    std::ostringstream w;
    w << collision << " lasts only " << steps_per_collision
      << " time steps (recommended >= " << kWarnStepsPerCollision << ")";
    c.warnings.push_back(w.str());
  }
  return c;
}

// The smallest grain's radius and mass.
std::pair<double, double> smallest_grain(const SceneConfig& s) {
  const double r = 0.5 * size_range(s.size_distribution).d_min;
  return {r, s.grain_material.density * (4.0 / 3.0) * M_PI * r * r * r};
}

}  // namespace

TimeStepChoice choose_time_step(const SceneConfig& s, double impact_speed) {
  const auto [r, m] = smallest_grain(s);
  const double rp = 0.5 * s.projectile.diameter;
  const double mp = s.projectile.material.density * (4.0 / 3.0) * M_PI * rp * rp * rp;

  TimeStepChoice c;
  c.rayleigh_time = rayleigh_time(r, s.grain_material);
  const double speed = std::max(impact_speed, 1e-3);
  const auto gp =
      make_contact_parameters(s.grain_material, s.projectile.material, s.grain_projectile);
  const auto gg = make_contact_parameters(s.grain_material, s.grain_material, s.grain_grain);
  c.hertz_time_impact =
      hertz_contact_time(m * mp / (m + mp), r * rp / (r + rp), gp.effective_youngs, speed);
  c.hertz_time_grains = hertz_contact_time(0.5 * m, 0.5 * r, gg.effective_youngs, speed);
  return checked_step(s.numerics, "numerics.time_step", c,
                      std::min(c.hertz_time_impact, c.hertz_time_grains),
                      "a collision at the impact speed");
}

TimeStepChoice choose_bed_time_step(const SceneConfig& s, double pour_speed) {
  const auto [r, m] = smallest_grain(s);
  TimeStepChoice c;
  c.rayleigh_time = rayleigh_time(r, s.grain_material);
  const auto gg = make_contact_parameters(s.grain_material, s.grain_material, s.grain_grain);
  c.hertz_time_grains =
      hertz_contact_time(0.5 * m, 0.5 * r, gg.effective_youngs, std::max(pour_speed, 1e-3));
  // The bed's own fraction, when set, replaces numerics' step for the preparation alone.
  const bool own_step = s.bed.rayleigh_fraction > 0.0;
  Numerics step = s.numerics;
  if (own_step) {
    step.time_step = 0.0;
    step.rayleigh_fraction = s.bed.rayleigh_fraction;
  }
  return checked_step(step, own_step ? "bed.rayleigh_fraction" : "numerics.time_step", c,
                      c.hertz_time_grains, "a grain collision at the pour's speed");
}

}  // namespace crater
