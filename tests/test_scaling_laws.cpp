// The literature's scaling laws (crater/model/scaling/, issue 17) against values worked by hand:
// PHYSICS.md's table (μ_rep = 0.52, ρ_p = 7865, ρ = 2600, D_p = 15 mm, H = h + δ_Katsuragi) and
// the paper's Katsuragi constants at μ_rep = 0.6, with the arithmetic written out beside each.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "crater/model/scaling/crater_size_laws.hpp"
#include "crater/model/scaling/impact_scales.hpp"
#include "crater/model/scaling/katsuragi_durian.hpp"
#include "crater/model/scaling/lambert_w.hpp"

namespace crater::scaling {
namespace {

constexpr double kRhoP = 7865, kRho = 2600, kDp = 0.015, kG = 9.81;
// m_p = 7865 π 0.015³/6 = 7865 × 1.767146e-6 = 0.0138986 kg.
constexpr double kMass = 0.0138986;
// The hand values below carry 6 significant digits.
constexpr double kHandRelative = 5e-6;
// PHYSICS.md's table is printed to 0.1 mm: half of that plus the rounding of the H it used.
constexpr double kTableTolerance = 0.06e-3;

void expect_hand(double got, double hand, const char* what) {
  EXPECT_NEAR(got, hand, kHandRelative * std::abs(hand)) << what;
}

struct Row {
  double h, inverse_froude, dc_uehara, depth_uehara, depth_katsuragi;
};
// PHYSICS.md, "Worked values".
constexpr Row kTable[] = {{0.01, 0.75, 26.8e-3, 7.9e-3, 11.0e-3},
                          {0.1, 0.075, 41.4e-3, 14.0e-3, 19.1e-3},
                          {1.0, 0.0075, 71.1e-3, 28.8e-3, 33.0e-3}};

double table_katsuragi_depth(double h) {
  const KatsuragiConstants k = katsuragi_constants(kRhoP, kRho, 0.52, kDp, kG);
  return katsuragi_depth(sphere_mass(kRhoP, kDp), k, free_fall_speed(h, kG), kG);
}

TEST(LambertW, InvertsWExpW) {
  for (double x : {-1.0 / std::numbers::e + 1e-9, -0.3, -0.1, 0.0, 0.5, 1.0, 10.0, 1e3, 1e6}) {
    const double w = lambert_w0(x);
    EXPECT_NEAR(w * std::exp(w), x, 1e-12 * (1.0 + std::abs(x))) << "x = " << x;
    EXPECT_GE(w, -1.0);
  }
  EXPECT_NEAR(lambert_w0(std::numbers::e), 1.0, 1e-14);  // 1 e¹ = e
  EXPECT_NEAR(lambert_w0(0.0), 0.0, 1e-15);
  EXPECT_NEAR(lambert_w0(1.0), 0.567143, 1e-6);  // the omega constant
  EXPECT_NEAR(lambert_w0(-1.0 / std::numbers::e), -1.0, 1e-6);
  EXPECT_THROW(lambert_w0(-0.5), std::domain_error);
}

TEST(ImpactScales, SphereMassFreeFallAndFroude) {
  expect_hand(sphere_mass(kRhoP, kDp), kMass, "m_p");
  // V_p = (2 × 9.81 × 0.1)^{1/2} = 1.96200^{1/2} = 1.40071 m/s (the table's 1.40).
  expect_hand(free_fall_speed(0.1, kG), 1.40071, "V_p at h = 0.1 m");
  for (const Row& row : kTable) {
    // Fr⁻¹ = g D_p/V_p² = D_p/(2h) for a free fall: 0.015/0.02 = 0.75, ...
    EXPECT_NEAR(inverse_froude(kDp, free_fall_speed(row.h, kG), kG), row.inverse_froude,
                1e-12 * row.inverse_froude)
        << "h = " << row.h;
  }
}

TEST(ImpactScales, GoldmanUmbanhowarTime) {
  // t_o = (7865/2600)^{1/4} (0.015/19.62)^{1/2} = 3.025^{1/4} × 7.64526e-4^{1/2}
  //     = 1.31881 × 0.0276501 = 0.0364651 s (PHYSICS.md: 0.0365 s).
  expect_hand(goldman_umbanhowar_time(kRhoP, kRho, kDp, kG), 0.0364651, "t_o");
  EXPECT_NEAR(goldman_umbanhowar_time(kRhoP, kRho, kDp, kG), 0.0365, 0.00005);
}

TEST(CraterSizeLaws, UeharaReproducesTheWorkedTable) {
  for (const Row& row : kTable) {
    const double total_drop = row.h + table_katsuragi_depth(row.h);
    EXPECT_NEAR(uehara_diameter(kRhoP, kRho, 0.52, kDp, total_drop), row.dc_uehara, kTableTolerance)
        << "h = " << row.h;
    EXPECT_NEAR(uehara_depth(kRhoP, kRho, 0.52, kDp, total_drop), row.depth_uehara, kTableTolerance)
        << "h = " << row.h;
  }
  // At H = 0.1 m exactly: ρ_p/(ρ μ²) = 3.025/0.2704 = 11.1871;
  // D_c = 0.90 × 11.1871^{1/4} × 0.015^{3/4} × 0.1^{1/4} = 0.90 × 1.82886 × 0.0428616 × 0.562341
  //     = 0.0396726 m; δ = 0.14 × 11.1871^{1/2} × 0.015^{2/3} × 0.1^{1/3}
  //     = 0.14 × 3.34472 × 0.0608220 × 0.464159 = 0.0132195 m.
  expect_hand(uehara_diameter(kRhoP, kRho, 0.52, kDp, 0.1), 0.0396726, "D_c at H = 0.1 m");
  expect_hand(uehara_depth(kRhoP, kRho, 0.52, kDp, 0.1), 0.0132195, "δ at H = 0.1 m");
}

TEST(CraterSizeLaws, SeguinWithItsConstantsAndLowerLimits) {
  const SeguinConstants c;
  EXPECT_EQ(c.prefactor, 0.37);
  EXPECT_EQ(c.prefactor_sigma, 0.01);
  EXPECT_EQ(c.density_exponent, 0.61);
  EXPECT_EQ(c.density_exponent_sigma, 0.02);
  EXPECT_EQ(c.drop_exponent, 0.40);
  EXPECT_EQ(c.drop_exponent_sigma, 0.04);
  const SeguinConstants low = c.lower_limits();
  EXPECT_DOUBLE_EQ(low.prefactor, 0.36);
  EXPECT_DOUBLE_EQ(low.density_exponent, 0.59);
  EXPECT_DOUBLE_EQ(low.drop_exponent, 0.36);
  // At H = 0.1 m: H/D_p = 6.66667; δ = 0.015 × 0.37 × 3.025^{0.61} × 6.66667^{0.40}
  //   = 0.015 × 0.37 × 1.96446 × 2.13581 = 0.0232862 m;
  // lower limits: 0.015 × 0.36 × 3.025^{0.59} × 6.66667^{0.36} = 0.015 × 0.36 × 1.92145 × 1.97974
  //   = 0.0205413 m.
  expect_hand(seguin_depth(kRhoP, kRho, kDp, 0.1), 0.0232862, "Seguin δ at H = 0.1 m");
  expect_hand(seguin_depth(kRhoP, kRho, kDp, 0.1, low), 0.0205413, "Seguin lower δ");
}

TEST(CraterSizeLaws, CollapseAxes) {
  // D_p^{2/3} H^{1/3} at H = 0.1 m: 0.0608220 × 0.464159 = 0.0282311 m.
  expect_hand(collapse_variable(kDp, 0.1), 0.0282311, "D_p^{2/3} H^{1/3}");
  // δ φ^{9/2} for δ = 20 mm, φ = 0.6: 0.02 × 0.6^{4.5} = 0.02 × 0.100388 = 0.00200775 m.
  expect_hand(collapsed_depth(0.02, 0.6, 4.5), 0.00200775, "δ φ^n");
  EXPECT_EQ(collapsed_depth(0.02, 0.6, 0.0), 0.02);
}

TEST(KatsuragiDurian, ConstantsAreThePapersAtMuRepSixTenths) {
  const KatsuragiConstants k = katsuragi_constants(kRhoP, kRho, 0.6, kDp, kG);
  // d₁ = 0.015 × (0.25/0.6) × 3.025 = 0.0189063 m;
  // κ = 12 × 0.6 × (2600/7865)^{1/2} × m_p g/D_p = 7.2 × 0.574960 × 9.08968 = 37.6287 N/m.
  expect_hand(k.d1, 0.0189063, "d₁");
  expect_hand(k.kappa, 37.6287, "κ");
  EXPECT_NEAR(k.kappa, 37.6287, 0.00005);  // the paper's Fig. drag(c)
  EXPECT_NEAR(k.d1, 0.0189, 0.00005);
  // ξ = m_p/d₁ = 0.0138986/0.0189063 = 0.735133 kg/m.
  expect_hand(katsuragi_xi(kMass, k.d1), 0.735133, "ξ");
}

TEST(KatsuragiDurian, DragAndInertialAcceleration) {
  const KatsuragiConstants k = katsuragi_constants(kRhoP, kRho, 0.6, kDp, kG);
  // F = m_p V²/d₁ + κ y at V = 1.4 m/s, y = 20 mm: 0.735133 × 1.96 + 37.6287 × 0.02
  //   = 1.44086 + 0.752574 = 2.19343 N.
  expect_hand(katsuragi_drag(kMass, k, 1.4, 0.02), 2.19343, "F_drag");
  // The model's a_y,inertial = V²/d₁ = 1.96/0.0189063 = 103.669 m/s².
  expect_hand(katsuragi_inertial_acceleration(k.d1, 1.4), 103.669, "V²/d₁");
  // The measured one, a_y + g − (κ/m_p) y, for a_y = 30 m/s² at y = 10 mm:
  // 30 + 9.81 − 2707.37 × 0.01 = 12.7363 m/s².
  expect_hand(inertial_acceleration(30.0, 0.01, k.kappa, kMass, kG), 12.7363, "a_y,inertial");
  // Consistency: a sphere feeling exactly the model's drag has a_y = F/m_p − g, and its measured
  // a_y,inertial is the model's V²/d₁.
  const double a_y = katsuragi_drag(kMass, k, 1.4, 0.02) / kMass - kG;
  EXPECT_NEAR(inertial_acceleration(a_y, 0.02, k.kappa, kMass, kG),
              katsuragi_inertial_acceleration(k.d1, 1.4), 1e-10);
}

TEST(KatsuragiDurian, DepthReproducesTheWorkedTable) {
  for (const Row& row : kTable) {
    EXPECT_NEAR(table_katsuragi_depth(row.h), row.depth_katsuragi, kTableTolerance)
        << "h = " << row.h;
  }
  // At h = 0.1 m, μ_rep = 0.52: d₁ = 0.0218149 m, κ = 32.6115 N/m, 2 m_p g/(κ d₁) = 0.383306;
  // the argument of W is (2 m_p × 1.962 − 2 m_p g d₁ − κ d₁²)/(κ d₁² e^{1.383306})
  //   = (0.0545381 − 0.00594872 − 0.0155195)/(0.0155195 × 3.98807) = 0.534310, W₀ = 0.369318;
  // δ = 0.5 × 0.0218149 × (1.383306 + 0.369318) = 0.0191167 m.
  expect_hand(table_katsuragi_depth(0.1), 0.0191167, "δ_Katsuragi at h = 0.1 m");
}

// The depth where m dV/dt = m g − m V²/d₁ − κ y brings the sphere to rest, integrated with RK4:
// an independent check of the closed form through W.
double integrated_depth(double mass, const KatsuragiConstants& k, double speed, double g) {
  double y = 0.0, v = speed;
  const double dt = 1e-6;
  auto accel = [&](double yy, double vv) { return g - katsuragi_drag(mass, k, vv, yy) / mass; };
  while (v > 0.0) {
    const double k1v = accel(y, v), k1y = v;
    const double k2v = accel(y + 0.5 * dt * k1y, v + 0.5 * dt * k1v), k2y = v + 0.5 * dt * k1v;
    const double k3v = accel(y + 0.5 * dt * k2y, v + 0.5 * dt * k2v), k3y = v + 0.5 * dt * k2v;
    const double k4v = accel(y + dt * k3y, v + dt * k3v), k4y = v + dt * k3v;
    y += dt / 6.0 * (k1y + 2 * k2y + 2 * k3y + k4y);
    v += dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
  }
  return y;
}

TEST(KatsuragiDurian, DepthIsWhereTheDragStopsTheSphere) {
  const KatsuragiConstants k = katsuragi_constants(kRhoP, kRho, 0.6, kDp, kG);
  for (double speed : {0.3, 1.4, 4.43}) {
    // V drops through 0 within one step of 1 µs, so the stop is located to ~V dt.
    EXPECT_NEAR(katsuragi_depth(kMass, k, speed, kG), integrated_depth(kMass, k, speed, kG), 2e-6)
        << "V_p = " << speed;
  }
}

}  // namespace
}  // namespace crater::scaling
