// A sphere launched sliding on the bottom plane: Coulomb friction decelerates it at μg until it
// rolls without slipping at 5/7 of its initial speed; rolling resistance then brings it to rest.
#include <gtest/gtest.h>

#include <cmath>

#include "crater/admission/time_step.hpp"
#include "engine_test_support.hpp"

namespace crater {
namespace {

using testing::kSand;
using testing::kSteel;

constexpr double kRadius = 5e-4, kMu = 0.5, kSpeed = 0.1, kG = 9.81;

Simulation sliding_sphere(double rolling_friction) {
  const ContactModel model = testing::uniform_model(kSand, kSteel, {0.6, kMu, rolling_friction});
  Particles g;
  g.add(0, Vec3::Zero(), kRadius, kSand.density);
  // Start at the static Hertz overlap so that the normal force already balances the weight.
  const double weight = g.mass[0] * kG;
  const double overlap = std::pow(
      weight / (4.0 / 3.0 * model.grain_wall.effective_youngs * std::sqrt(kRadius)), 2.0 / 3.0);
  g.position[0] = Vec3(0, kRadius - overlap, 0);
  g.velocity[0] = Vec3(kSpeed, 0, 0);
  const double dt = 0.1 * rayleigh_time(kRadius, kSand);
  return Simulation(g, ContainerWalls{0.0, 10.0, std::nullopt}, model, testing::settings(dt, kG));
}

// Slip speed of the contact point: v_x + ω_z r (rolling forwards in +x spins about −z).
double slip(const Simulation& s) {
  return s.grains().velocity[0].x() + s.grains().angular_velocity[0].z() * kRadius;
}

TEST(SlidingSphere, DeceleratesAtMuGThenRollsAtFiveSevenths) {
  Simulation sim = sliding_sphere(0.0);
  const double sliding_time = kSpeed / (3.5 * kMu * kG);  // v0 − μgt = (5/2)μgt
  // Deceleration measured over the middle of the sliding phase.
  sim.run(static_cast<std::int64_t>(0.2 * sliding_time / sim.time_step()));
  const double t1 = sim.time(), v1 = sim.grains().velocity[0].x();
  sim.run(static_cast<std::int64_t>(0.6 * sliding_time / sim.time_step()));
  const double t2 = sim.time(), v2 = sim.grains().velocity[0].x();
  EXPECT_NEAR((v1 - v2) / (t2 - t1), kMu * kG, 0.01 * kMu * kG);

  while (slip(sim) > 1e-4 * kSpeed && sim.time() < 3 * sliding_time) sim.step();
  EXPECT_NEAR(sim.time(), sliding_time, 0.02 * sliding_time);
  EXPECT_NEAR(sim.grains().velocity[0].x(), 5.0 / 7.0 * kSpeed, 0.01 * kSpeed);
  // Without rolling resistance it keeps rolling at that speed.
  sim.run(static_cast<std::int64_t>(5 * sliding_time / sim.time_step()));
  EXPECT_NEAR(sim.grains().velocity[0].x(), 5.0 / 7.0 * kSpeed, 0.01 * kSpeed);
  EXPECT_LT(std::abs(slip(sim)), 1e-3 * kSpeed);
}

TEST(SlidingSphere, RollingResistanceBringsItToRest) {
  Simulation sim = sliding_sphere(0.3);
  // Rolling torque μ_r r F_n decelerates a rolling sphere at about μ_r g / 1.4.
  const double sliding_time = kSpeed / (3.5 * kMu * kG);
  const double rolling_speed = 5.0 / 7.0 * kSpeed, rolling_deceleration = 0.3 * kG / 1.4;
  const double stop_time = sliding_time + rolling_speed / rolling_deceleration;
  sim.run(static_cast<std::int64_t>(2 * stop_time / sim.time_step()));
  EXPECT_LT(std::abs(sim.grains().velocity[0].x()), 1e-3 * kSpeed);
  EXPECT_LT(std::abs(sim.grains().angular_velocity[0].z()) * kRadius, 1e-3 * kSpeed);
  // It slid, then rolled on before stopping (a rolling distance v²/2a, within 30 %).
  const double sliding_distance =
      kSpeed * sliding_time - 0.5 * kMu * kG * sliding_time * sliding_time;
  const double rolling_distance = rolling_speed * rolling_speed / (2 * rolling_deceleration);
  EXPECT_NEAR(sim.grains().position[0].x(), sliding_distance + rolling_distance,
              0.3 * rolling_distance);
}

}  // namespace
}  // namespace crater
