// Far-field quiescence (solver/crater/quiescence.hpp): sleepers keep the exact force of their
// frozen contacts, a moving grain wakes the grains of its neighbour list, sleepers do not move,
// and an impact with quiescence matches the full model within the bed-to-bed spread.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <utility>

#include "crater/admission/time_step.hpp"
#include "crater/bed_preparation.hpp"
#include "crater/impact_run.hpp"
#include "engine_test_support.hpp"

namespace crater {
namespace {

// The engine tests' small bed, struck by a 10 mm sphere.
SceneConfig impact_scene() {
  SceneConfig s = testing::small_bed_scene(0.3);
  s.projectile.diameter = 0.010;
  s.stop.max_time = 0.1;
  return s;
}

const PreparedBed& shared_bed() {
  static const PreparedBed bed = prepare_bed(impact_scene(), nullptr, nullptr);
  return bed;
}

// The bed at rest, without a projectile, with quiescence (wake at 1 mm/s or at this fraction of
// the weight). `shuffle` rebuilds the lists every step and re-sorts the grains at every
// rebuild, so that the bookkeeping must survive both.
Simulation resting_bed_simulation(double force_fraction = 0.5, bool shuffle = false) {
  const SceneConfig scene = impact_scene();
  const PreparedBed& bed = shared_bed();
  SimulationSettings settings = simulation_settings(scene, choose_time_step(scene, 1.0).time_step);
  settings.quiescence = {true, 1e-3, 50, force_fraction};
  settings.rebuild_every_step = shuffle;
  if (shuffle) settings.sort_every_rebuilds = 1;
  Simulation sim(bed.grains,
                 ContainerWalls{bed.bottom_height, 0.5 * scene.container.diameter, std::nullopt},
                 ContactModel::from_scene(scene), settings);
  sim.resume(bed.contacts);
  sim.run(1000);
  return sim;
}

std::size_t sleepers(const Particles& g) {
  return static_cast<std::size_t>(std::count(g.asleep.begin(), g.asleep.begin() + g.owned(), 1));
}

void expect_exact_frozen_forces(const Simulation& sim) {
  const Particles& g = sim.grains();
  ASSERT_GT(sleepers(g), g.owned() * 8 / 10) << "a relaxed bed mostly sleeps";
  std::map<std::pair<std::int64_t, std::int64_t>, ContactHistory> history;
  for (const PairContactRecord& r : sim.active_contacts()) history[{r.id_a, r.id_b}] = r.history;
  // Brute force: every sleeper's frozen force is the sum of its contacts with other sleepers.
  double worst = 0.0;
  for (std::size_t i = 0; i < g.owned(); ++i) {
    if (!g.asleep[i]) continue;
    Vec3 expected = Vec3::Zero();
    for (std::size_t j = 0; j < g.owned(); ++j) {
      if (j == i || !g.asleep[j]) continue;
      // Records are oriented from the lower id to the higher: evaluate in that orientation.
      const bool i_first = g.id[i] < g.id[j];
      const std::size_t a = i_first ? i : j, b = i_first ? j : i;
      const auto found = history.find({g.id[a], g.id[b]});
      const auto out = evaluate_pair_now(g, a, b, sim.model().grain_grain,
                                         found == history.end() ? ContactHistory{} : found->second);
      if (out) expected += i_first ? out->force_on_i : Vec3(-out->force_on_i);
    }
    const double err = (g.frozen_force[i] - expected).norm() / (g.mass[i] * 9.81);
    worst = std::max(worst, err);
  }
  EXPECT_LT(worst, 1e-9) << "frozen force error, in units of the grain's weight";
}

TEST(Quiescence, SleepersKeepTheExactForceOfTheirFrozenContacts) {
  expect_exact_frozen_forces(resting_bed_simulation());
}

TEST(Quiescence, FrozenForcesSurviveListRebuildsAndResorting) {
  expect_exact_frozen_forces(resting_bed_simulation(0.5, /*shuffle=*/true));
}

TEST(Quiescence, AMovingGrainWakesExactlyItsListPartners) {
  // No wake on force here (a threshold of 10⁶ weights): only the fast-partner rule can act. A
  // twin, stepped without the push, tells the mover's doing from the bed's own stirring.
  Simulation sim = resting_bed_simulation(1e6);
  Simulation twin = resting_bed_simulation(1e6);
  twin.step();
  const Particles& control = twin.grains();
  Particles& g = sim.grains();
  const Particles before = g;
  // The sleeper nearest the top centre is woken and pushed down at 0.1 m/s (100 × wake speed).
  std::size_t k = g.owned();
  for (std::size_t i = 0; i < g.owned(); ++i) {
    const auto score = [&](std::size_t j) {
      return g.position[j].y() - std::abs(g.position[j].x());
    };
    if (g.asleep[i] && (k == g.owned() || score(i) > score(k))) k = i;
  }
  ASSERT_LT(k, g.owned());
  g.asleep[k] = 0;
  g.frozen_force[k].setZero();
  g.frozen_torque[k].setZero();
  g.velocity[k] = Vec3(0.0, -0.1, 0.0);
  sim.step();
  const double skin = sim.settings().skin;
  std::size_t woken = 0;
  for (std::size_t i = 0; i < g.owned(); ++i) {
    if (i == k || !before.asleep[i]) continue;
    const double gap =
        (before.position[i] - before.position[k]).norm() - before.radius[i] - before.radius[k];
    // The list holds the pairs within reach + skin of its last build (the bed was at rest since).
    if (gap < 0.9 * skin) {
      EXPECT_EQ(g.asleep[i], 0) << "grain " << i << " in the mover's list still sleeps";
    }
    if (gap > 1.1 * skin) {
      EXPECT_EQ(g.asleep[i], control.asleep[i])
          << "grain " << i << " beyond the mover's list changed";
    }
    if (g.asleep[i]) {
      EXPECT_EQ(g.position[i], before.position[i]) << "a sleeper moved";
    } else {
      ++woken;
    }
  }
  EXPECT_GE(woken, 3u) << "a grain in a packed bed touches several others";
  std::printf("one moving grain woke %zu of %zu sleepers\n", woken, sleepers(before));
}

// The spread between random beds measured on tiny.json (5 beds: δ ± 5.6 %, D_0 ± 7.7 %, one
// standard deviation): a reduction must not be visible next to the randomness of the bed. One
// run against one run on the same bed differs by chance as much as two beds do (a rounding-level
// change of an impact moves δ and D_c by a bed's spread: docs/model.md, "The round-off spread"),
// so the difference of the two has √2 σ and its 95 % bound is 2√2 σ.
constexpr double kDepthSpread = 0.056;
constexpr double kCraterSpread = 0.077;
const double kPairBound = 2.0 * std::sqrt(2.0);

void expect_within_bed_spread(const RunResult& full, const RunResult& reduced, const char* label) {
  const ImpactObservables& a = full.observables;
  const ImpactObservables& b = reduced.observables;
  std::printf(
      "%s: delta %.5g m (full %.5g), D_0 %.4g m (full %.4g), a_peak %.4g g (full %.4g), awake "
      "%.3f\n",
      label, b.penetration_depth, a.penetration_depth, b.crater_diameter_zero,
      a.crater_diameter_zero, b.peak_acceleration_g, a.peak_acceleration_g,
      reduced.model.awake_fraction);
  EXPECT_NEAR(b.penetration_depth, a.penetration_depth,
              kPairBound * kDepthSpread * a.penetration_depth)
      << label;
  EXPECT_NEAR(b.crater_diameter_zero, a.crater_diameter_zero,
              kPairBound * kCraterSpread * a.crater_diameter_zero)
      << label;
}

TEST(Quiescence, ImpactMatchesTheFullModelWithinTheBedSpreadWhileIntegratingFewerGrains) {
  const SceneConfig full = impact_scene();
  SceneConfig strict = full, loose = full;
  strict.model.quiescence.enabled = true;  // defaults: 1e-3 V_p, 0.1 m g
  loose.model.quiescence = {true, 1e-2, 50, 1.0};
  const RunResult a = run_impact(plan_for(full), shared_bed(), {}, serial_communicator());
  const RunResult b = run_impact(plan_for(strict), shared_bed(), {}, serial_communicator());
  const RunResult c = run_impact(plan_for(loose), shared_bed(), {}, serial_communicator());
  EXPECT_DOUBLE_EQ(a.model.awake_fraction, 1.0);
  expect_within_bed_spread(a, b, "default thresholds");
  expect_within_bed_spread(a, c, "loose thresholds");
  EXPECT_LT(b.model.awake_fraction, 1.0);
  EXPECT_LT(c.model.awake_fraction, 0.8) << "loose thresholds must save work to be worth it";
}

}  // namespace
}  // namespace crater
