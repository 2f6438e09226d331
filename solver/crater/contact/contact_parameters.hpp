// Constants of one kind of contact (grain–grain, grain–projectile, grain–wall), computed once
// from the two materials and the pair's coefficients (paper's Appendix, Eqs. for E_c, G_c, β).
#pragma once

#include <cmath>

#include "crater/contact/contact_sub_models.hpp"
#include "crater/contact/material.hpp"

namespace crater {

struct ContactParameters {
  double effective_youngs = 0.0;  // E_c = [(1−ν_i²)/E_i + (1−ν_j²)/E_j]⁻¹
  double effective_shear = 0.0;   // G_c = [2(2−ν_i)(1+ν_i)/E_i + 2(2−ν_j)(1+ν_j)/E_j]⁻¹
  double damping_factor = 0.0;    // −2√(5/6) β ≥ 0, with β = ln ε / √(ln² ε + π²)
  double friction = 0.0;          // μ
  double rolling_friction = 0.0;  // μ_r
  // Derived once so that the damping coefficients cost one square root per contact:
  // γ_n = damping_factor √(2 E_c) √(a m_c) and γ_t = damping_factor √(8 G_c) √(a m_c), a = √(r_c
  // δ_n).
  double normal_damping_scale = 0.0;      // damping_factor √(2 E_c)
  double tangential_damping_scale = 0.0;  // damping_factor √(8 G_c)
  // The scene's forms and their parameters: the force loops dispatch on the forms once per call
  // (sub_model_registry.hpp), the kernels read the parameters.
  ContactSubModels forms;
};

inline double damping_ratio_beta(double restitution) {
  const double log_e = std::log(restitution);
  return log_e / std::sqrt(log_e * log_e + M_PI * M_PI);
}

inline ContactParameters make_contact_parameters(const Material& a, const Material& b,
                                                 const PairCoefficients& coefficients,
                                                 const ContactSubModels& forms = {}) {
  auto compliance = [](const Material& m) {
    return (1.0 - m.poisson_ratio * m.poisson_ratio) / m.youngs_modulus;
  };
  auto shear_compliance = [](const Material& m) {
    return 2.0 * (2.0 - m.poisson_ratio) * (1.0 + m.poisson_ratio) / m.youngs_modulus;
  };
  ContactParameters p;
  p.effective_youngs = 1.0 / (compliance(a) + compliance(b));
  p.effective_shear = 1.0 / (shear_compliance(a) + shear_compliance(b));
  p.damping_factor = -2.0 * std::sqrt(5.0 / 6.0) * damping_ratio_beta(coefficients.restitution);
  p.friction = coefficients.friction;
  p.rolling_friction = coefficients.rolling_friction;
  p.normal_damping_scale = p.damping_factor * std::sqrt(2.0 * p.effective_youngs);
  p.tangential_damping_scale = p.damping_factor * std::sqrt(8.0 * p.effective_shear);
  p.forms = forms;
  return p;
}

}  // namespace crater
