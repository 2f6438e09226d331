// Contact law against analytic results: restitution, Hertz duration and force, energy
// consistency, and the Coulomb cap in oblique impacts.
#include <gtest/gtest.h>

#include <cmath>

#include "crater/admission/time_step.hpp"
#include "crater/contact/contact_law.hpp"
#include "engine_test_support.hpp"

namespace crater {
namespace {

using testing::kSand;

struct CollisionOutcome {
  double restitution;
  double duration;
};

// Two equal sand grains approach head-on at relative speed v, with no gravity and no friction.
CollisionOutcome head_on_collision(double restitution, double v, double steps_per_hertz_time) {
  const double r = 5e-4;
  const double t_hertz = testing::equal_sphere_hertz_time(r, kSand, v);
  Particles g;
  g.add(0, Vec3(-r - 1e-7, 0, 0), r, kSand.density);
  g.add(1, Vec3(r + 1e-7, 0, 0), r, kSand.density);
  g.velocity[0] = Vec3(0.5 * v, 0, 0);
  g.velocity[1] = Vec3(-0.5 * v, 0, 0);
  Simulation sim(g, testing::far_walls(),
                 testing::uniform_model(kSand, testing::kSteel, {restitution, 0.0, 0.0}),
                 testing::settings(t_hertz / steps_per_hertz_time));
  double touch = -1.0;
  for (int k = 0; k < 100 * static_cast<int>(steps_per_hertz_time); ++k) {
    sim.step();
    const double gap = (sim.grains().position[1] - sim.grains().position[0]).norm() - 2 * r;
    if (gap < 0 && touch < 0) touch = sim.time();
    if (touch >= 0 && gap > 0) {
      const double v_after = sim.grains().velocity[1].x() - sim.grains().velocity[0].x();
      return {v_after / v, sim.time() - touch};
    }
  }
  ADD_FAILURE() << "the grains never separated";
  return {0, 0};
}

class RestitutionTest : public ::testing::TestWithParam<std::tuple<double, double>> {};

// PHYSICS.md: with these formulas the rebound restitution equals ε to better than 0.1 % at any
// speed.
TEST_P(RestitutionTest, ReboundMatchesEpsilonWithinTenthOfPercent) {
  const auto [epsilon, speed] = GetParam();
  const CollisionOutcome c = head_on_collision(epsilon, speed, 2000.0);
  EXPECT_NEAR(c.restitution, epsilon, 1e-3 * epsilon) << "ε = " << epsilon << ", v = " << speed;
}

INSTANTIATE_TEST_SUITE_P(EpsilonsAndSpeeds, RestitutionTest,
                         ::testing::Combine(::testing::Values(0.3, 0.6, 0.9),
                                            ::testing::Values(0.01, 0.1, 1.0, 5.0)));

// Undamped Hertz collision: duration 2.87 (m_c²/(r_c E_c² v))^{1/5} (ε → 1).
TEST(HertzDuration, ElasticCollisionLastsTheHertzTime) {
  for (double v : {0.01, 1.0, 5.0}) {
    const CollisionOutcome c = head_on_collision(1.0, v, 400.0);
    const double expected = testing::equal_sphere_hertz_time(5e-4, kSand, v);
    EXPECT_NEAR(c.duration, expected, 0.02 * expected) << "v = " << v;
    EXPECT_NEAR(c.restitution, 1.0, 1e-4);
  }
}

TEST(HertzForce, StaticForceIsFourThirdsEcSqrtRcDeltaToThreeHalves) {
  const ContactParameters p = make_contact_parameters(kSand, testing::kSteel, {0.6, 0.5, 0.0});
  const double r_c = 4e-4;
  for (double overlap : {1e-7, 1e-6, 1e-5}) {
    const NormalForce f = hertz_normal_force(overlap, 0.0, r_c, 1e-6, p);
    const double expected =
        4.0 / 3.0 * p.effective_youngs * std::sqrt(r_c) * std::pow(overlap, 1.5);
    EXPECT_NEAR(f.magnitude, expected, 1e-12 * expected);
  }
}

TEST(HertzForce, ElasticForceIsMinusTheEnergyDerivative) {
  const ContactParameters p = make_contact_parameters(kSand, kSand, {0.6, 0.5, 0.0});
  const double r_c = 2.5e-4;
  for (double overlap : {1e-7, 1e-6, 1e-5}) {
    const double h = 1e-4 * overlap;
    // U(δ) decreases as the spheres separate; F = dU/dδ (central difference, error O(h²)).
    const double derivative =
        (hertz_elastic_energy(overlap + h, r_c, p) - hertz_elastic_energy(overlap - h, r_c, p)) /
        (2 * h);
    const double force = hertz_normal_force(overlap, 0.0, r_c, 1e-6, p).magnitude;
    EXPECT_NEAR(derivative, force, 1e-6 * force);
  }
}

TEST(EffectiveModuli, MatchThePaperFormulas) {
  const ContactParameters p = make_contact_parameters(kSand, testing::kSteel, {0.6, 0.5, 0.3});
  const double ec = 1.0 / ((1 - 0.09) / 1e8 + (1 - 0.09) / 2e11);
  const double gc = 1.0 / (2 * 1.7 * 1.3 / 1e8 + 2 * 1.7 * 1.3 / 2e11);
  EXPECT_NEAR(p.effective_youngs, ec, 1e-9 * ec);
  EXPECT_NEAR(p.effective_shear, gc, 1e-9 * gc);
  const double beta = std::log(0.6) / std::sqrt(std::log(0.6) * std::log(0.6) + M_PI * M_PI);
  EXPECT_NEAR(p.damping_factor, -2 * std::sqrt(5.0 / 6.0) * beta, 1e-12);
}

// A spinning grain strikes a wall obliquely: at every step of the contact |F_t| ≤ μ F_n in the
// capped spring + dashpot form (LIGGGHTS' form tests only the spring:
// test_engine_contact_sub_models).
TEST(CoulombCap, TangentialForceNeverExceedsMuTimesNormalForce) {
  const double r = 5e-4, mu = 0.3;
  Particles g;
  g.add(0, Vec3(0, r + 1e-7, 0), r, kSand.density);
  g.velocity[0] = Vec3(0.8, -0.5, 0.3);
  g.angular_velocity[0] = Vec3(200, -50, 400);
  ContainerWalls walls{0.0, 10.0, std::nullopt};
  ContactSubModels lammps;
  lammps.tangential = TangentialModel::kCappedSpringDashpot;
  const ContactModel model = testing::uniform_model(kSand, testing::kSteel, {0.6, mu, 0.1}, lammps);
  Simulation sim(g, walls, model, testing::settings(2e-8, 9.81));
  int contact_steps = 0, sliding_steps = 0;
  for (int k = 0; k < 20000; ++k) {
    sim.step();
    const Vec3 contact = sim.grains().force[0] - sim.grains().mass[0] * sim.settings().gravity;
    if (contact.isZero(0.0)) continue;
    ++contact_steps;
    const double fn = contact.y();
    const double ft = std::hypot(contact.x(), contact.z());
    ASSERT_LE(ft, mu * std::max(fn, 0.0) * (1 + 1e-12) + 1e-300) << "step " << k;
    if (ft > 0.999 * mu * fn) ++sliding_steps;
  }
  EXPECT_GT(contact_steps, 50);
  EXPECT_GT(sliding_steps, 10);  // the cap was actually reached
}

TEST(TimeStepChoice, RefusesAStepBeyondTheStableLimit) {
  SceneConfig s;
  s.grain_material = kSand;
  s.projectile.material = {2e10, 0.3, 7865};
  s.size_distribution = {{0.001, 10}};
  const double t_r = rayleigh_time(5e-4, kSand);
  s.numerics.time_step = 0.1 * t_r;
  EXPECT_NO_THROW(choose_time_step(s, 1.0));
  s.numerics.time_step = t_r;
  try {
    choose_time_step(s, 1.0);
    FAIL() << "a time step of one Rayleigh time was accepted";
  } catch (const UnstableTimeStep& e) {
    EXPECT_NE(std::string(e.what()).find("numerics.time_step"), std::string::npos) << e.what();
  }
}

TEST(TimeStepChoice, RayleighTimeOfThePapersSmallestGrain) {
  // PHYSICS.md: for d = 0.6 mm sand, T_R ≈ 8.4 µs, so the paper's 0.8 µs is below 10 %.
  EXPECT_NEAR(rayleigh_time(3e-4, kSand), 8.4e-6, 0.05e-6);
}

}  // namespace
}  // namespace crater
