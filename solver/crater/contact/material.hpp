// What the contact law is computed from (paper's Appendix and Table III): the two bodies'
// materials and the coefficients of their kind of contact. The scene (scene_config.hpp) holds
// one per body and per kind of contact; contact_parameters.hpp turns them into the law's
// constants.
#pragma once

namespace crater {

struct Material {
  double youngs_modulus = 0.0;  // E (Pa)
  double poisson_ratio = 0.0;   // ν
  double density = 0.0;         // ρ (kg/m³)
};

// Coefficients of one kind of contact (paper's Table III).
struct PairCoefficients {
  double restitution = 0.6;       // ε in (0, 1]
  double friction = 0.5;          // μ (Coulomb)
  double rolling_friction = 0.0;  // μ_r
};

}  // namespace crater
