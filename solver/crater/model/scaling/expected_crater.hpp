// Expected crater size from the literature's correlations (PHYSICS.md, "Correlations"), used to
// size a container before any grain is simulated (model/auto_sizing.cpp) and, through the C ABI,
// by the analysis for its reference lines. It only combines the laws of the files beside it.
// All inputs and outputs in SI units.
#pragma once

namespace crater {

struct ImpactCorrelationInput {
  double projectile_diameter = 0.0;  // D_p
  double projectile_density = 0.0;   // ρ_p
  double grain_density = 0.0;        // ρ
  double repose_friction = 0.52;     // μ_rep, tangent of the angle of repose
  double drop_height = 0.0;          // h
  double impact_speed = 0.0;         // V_p
  double gravity = 9.81;
};

struct ExpectedCrater {
  double depth_katsuragi = 0.0;  // δ, Katsuragi & Durian (drag m V²/d₁ + κ y)
  double depth_uehara = 0.0;     // δ = 0.14 (ρ_p/(ρ μ²))^{1/2} D_p^{2/3} H^{1/3}
  double diameter_uehara = 0.0;  // D_c = 0.90 (ρ_p/(ρ μ²))^{1/4} D_p^{3/4} H^{1/4}
  double total_drop = 0.0;       // H = h + δ_Katsuragi (as PHYSICS.md's worked values)
  double depth() const { return depth_katsuragi > depth_uehara ? depth_katsuragi : depth_uehara; }
};

ExpectedCrater expected_crater(const ImpactCorrelationInput& in);

}  // namespace crater
