// The projectile's own neighbour list must never miss a contact. It is rebuilt more often than
// the grain list, so a grain's displacement since the *grain* list's build does not bound its
// displacement since the *projectile* list's build: a grain that moved away before that build
// and back after it has moved twice as far as the grain list knows.
#include <gtest/gtest.h>

#include <utility>

#include "engine_test_support.hpp"

namespace crater {
namespace {

using testing::kSand;

constexpr double kGrainRadius = 1e-3;
constexpr double kProjectileRadius = 1e-2;  // its list's skin: max(skin, r_p / 4) = 2.5 mm
constexpr double kSkin = 1e-3;              // the grain list is rebuilt after a 0.5 mm move
constexpr double kSpeed = 1.0;              // m/s, projectile and grain alike
constexpr double kDt = 1e-6;

double gap(const Simulation& sim) {
  return (sim.grains().position[0] - sim.projectile().position).norm() - kGrainRadius -
         kProjectileRadius;
}

// One grain 4.2 mm ahead of a projectile moving at 1 m/s along +x, no gravity. The grain first
// moves 0.45 mm away (so the projectile list's rebuild at 2.05 mm of projectile travel leaves it
// out, 2.6 mm away), then 0.9 mm back and stops: it never strays 0.5 mm from where the grain
// list was built, so only the projectile list can catch it. The projectile reaches it after
// 3.75 mm of travel; a list that trusts the grain list's 0.45 mm rebuilds only after 4.1 mm.
TEST(ProjectileList, CatchesAGrainThatMovedAwayAndBackBetweenItsBuilds) {
  Particles g;
  g.add(0, Vec3(kProjectileRadius + kGrainRadius + 4.2e-3, 0, 0), kGrainRadius, kSand.density);
  Simulation sim(g, testing::far_walls(),
                 testing::uniform_model(kSand, testing::kSteel, {0.6, 0.5, 0.0}),
                 testing::settings(kDt, 0.0, kSkin));
  ProjectileState p = ProjectileState::make(2 * kProjectileRadius, 7865.0);
  p.velocity = Vec3(kSpeed, 0, 0);
  sim.set_projectile(p);
  const double start_x = sim.grains().position[0].x();

  sim.grains().velocity[0] = Vec3(kSpeed, 0, 0);
  while (sim.grains().position[0].x() < start_x + 0.45e-3) sim.step();
  sim.grains().velocity[0] = Vec3::Zero();
  // The projectile list is rebuilt once the projectile has travelled 2.05 mm: go past that.
  while (sim.projectile().position.x() < 2.1e-3) sim.step();
  ASSERT_GT(gap(sim), 2.5e-3);  // left out of the list just built
  const std::int64_t grain_list_builds = sim.list_rebuilds();
  sim.grains().velocity[0] = Vec3(-kSpeed, 0, 0);
  while (sim.grains().position[0].x() > start_x - 0.45e-3) sim.step();
  sim.grains().velocity[0] = Vec3::Zero();
  ASSERT_GT(gap(sim), 0.5e-3);

  int overlapping_steps = 0;
  while (overlapping_steps < 20 && sim.time() < 0.01) {
    sim.step();
    if (gap(sim) >= 0.0) continue;
    ++overlapping_steps;
    ASSERT_GT(sim.projectile().contact_force.norm(), 0.0)
        << "overlap " << -gap(sim) << " m with no force at t = " << sim.time();
  }
  EXPECT_EQ(overlapping_steps, 20);
  EXPECT_EQ(sim.list_rebuilds(), grain_list_builds);  // the grain list never saw the grain move
}

// A projectile placed touching a resumed bed (whose stored forces are its state) starts with its
// contact forces in its first half kick, as on a bed whose forces are computed: one grain at
// rest without gravity (its stored force, zero, is its state's), the projectile overlapping it
// by 1 µm and moving into it. After one step both hold the same projectile and grain velocity.
TEST(ProjectileList, ANewProjectileOnAResumedBedKicksWithItsContactForce) {
  const auto one_step = [](bool resumed) {
    Particles g;
    g.add(0, Vec3::Zero(), kGrainRadius, kSand.density);
    Simulation sim(g, testing::far_walls(),
                   testing::uniform_model(kSand, testing::kSteel, {0.6, 0.5, 0.0}),
                   testing::settings(kDt, 0.0, kSkin));
    if (resumed) sim.resume({});
    ProjectileState p = ProjectileState::make(2 * kProjectileRadius, 7865.0);
    p.position = Vec3(-(kProjectileRadius + kGrainRadius - 1e-6), 0, 0);
    p.velocity = Vec3(kSpeed, 0, 0);
    sim.set_projectile(p);
    sim.step();
    return std::pair{sim.projectile().velocity, sim.grains().velocity[0]};
  };
  const auto [computed, computed_grain] = one_step(false);
  const auto [resumed, resumed_grain] = one_step(true);
  ASSERT_LT(computed.x(), kSpeed);  // the contact slowed it within the step
  EXPECT_EQ(resumed.x(), computed.x());
  EXPECT_EQ(resumed_grain.x(), computed_grain.x());
}

}  // namespace
}  // namespace crater
