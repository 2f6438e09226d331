// Energy conservation of the integrator and detection of unstable time steps.
#include <gtest/gtest.h>

#include <random>

#include "crater/admission/time_step.hpp"
#include "crater/diagnostics/energy.hpp"
#include "engine_test_support.hpp"

namespace crater {
namespace {

using testing::kSand;

// Elastic, frictionless polydisperse grains with random velocities in a closed cylinder
// (gravity on, so they also rain onto the bottom): a dense granular gas.
Simulation dense_gas(PairSearch search, double rayleigh_fraction, int health_check_interval) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Particles g;
  const int per_side = 8;
  for (int i = 0; i < per_side * per_side * per_side; ++i) {
    const int a = i % per_side, b = (i / per_side) % per_side, c = i / (per_side * per_side);
    const Vec3 x(-4.2e-3 + 1.2e-3 * a, 1e-3 + 1.2e-3 * b, -4.2e-3 + 1.2e-3 * c);
    if (x.x() * x.x() + x.z() * x.z() > 5.4e-3 * 5.4e-3) continue;
    g.add(i, x, 0.5e-3 * (0.6 + 0.5 * unit(rng)), kSand.density);
    g.velocity.back() = Vec3(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5);
  }
  const double dt = rayleigh_fraction * rayleigh_time(0.3e-3, kSand);
  SimulationSettings s = testing::settings(dt, 9.81, 1e-4);
  s.search = search;
  s.health_check_interval = health_check_interval;
  const ContactModel model = testing::uniform_model(kSand, testing::kSteel, {1.0, 0.0, 0.0});
  return Simulation(g, ContainerWalls{0.0, 6e-3, 1.2e-2}, model, s);
}

class DenseGasEnergy : public ::testing::TestWithParam<PairSearch> {};

TEST_P(DenseGasEnergy, DriftsLessThanOneIn10000AtTheDefaultStep) {
  Simulation sim = dense_gas(GetParam(), 0.1, 1 << 30);  // the test measures energy itself
  sim.step();
  const EnergyBreakdown start = mechanical_energy(sim.mechanical_system());
  double worst = 0.0;
  std::int64_t collisions = 0;
  for (int block = 0; block < 40; ++block) {
    sim.run(500);
    collisions += sim.last_contacts().contacts;
    worst = std::max(worst,
                     std::abs(mechanical_energy(sim.mechanical_system()).total() - start.total()) /
                         start.total());
  }
  EXPECT_GT(collisions, 40);                      // grains did collide
  EXPECT_GT(start.kinetic, 0.1 * start.total());  // and kinetic energy is a real part of it
  EXPECT_LT(worst, 1e-4);
}

INSTANTIATE_TEST_SUITE_P(BothPairSearches, DenseGasEnergy,
                         ::testing::Values(PairSearch::kCellList, PairSearch::kBruteForce));

// At 3 Rayleigh times per step the same gas blows up, and the run stops with a clear error
// instead of carrying on.
TEST(Blowup, AnUnstableStepIsDetectedAndReported) {
  Simulation sim = dense_gas(PairSearch::kCellList, 3.0, 200);
  try {
    for (int k = 0; k < 20000; ++k) sim.step();
    FAIL() << "an unstable run went on silently";
  } catch (const NumericalInstability& e) {
    EXPECT_NE(std::string(e.what()).find("blow-up"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace crater
