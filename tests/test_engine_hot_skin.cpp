// Hot skins (NeighborList::set_hot_grains, neighbor/hot_grains.hpp): grains given a thicker skin
// get exactly the pairs an O(N²) search with each pair's reach r_i + r_j + (s_i + s_j)/2 finds,
// no pair can touch unlisted while every grain has moved less than half its own skin, and an
// impact run with hot skins follows the trajectory of one whose lists are rebuilt every step,
// and a checkpoint's resume keeps the skins the run chose.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <utility>

#include "crater/admission/time_step.hpp"
#include "crater/neighbor/hot_grains.hpp"
#include "crater/neighbor/neighbor_list.hpp"
#include "crater/simulation/velocity_verlet.hpp"
#include "engine_test_support.hpp"

namespace crater {
namespace {

using testing::kSand;
using PairSet = std::set<std::pair<std::int64_t, std::int64_t>>;

constexpr double kSkin = 1e-4, kHotSkin = 4e-4;

// A polydisperse cloud (diameters 0.6–1.4 mm) in a 1 cm box, its last `ghosts` entries ghosts.
Particles cloud(int n, std::size_t ghosts, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> pos(0.0, 0.01), diameter(6e-4, 1.4e-3);
  Particles g;
  for (int i = 0; i < n; ++i)
    g.add(i, Vec3(pos(rng), pos(rng), pos(rng)), 0.5 * diameter(rng), 2600);
  g.ghost_count = ghosts;
  return g;
}

std::vector<std::uint8_t> every_tenth_hot(std::size_t n) {
  std::vector<std::uint8_t> hot(n);
  for (std::size_t i = 0; i < n; i += 10) hot[i] = 1;
  return hot;
}

PairSet pairs_of(const NeighborList& list, const Particles& g) {
  PairSet pairs;
  for (std::size_t i = 0; i < g.owned(); ++i) {
    for (std::size_t k = list.offset[i]; k < list.offset[i + 1]; ++k) {
      const auto a = g.id[i], b = g.id[list.partner[k]];
      EXPECT_TRUE(pairs.emplace(std::min(a, b), std::max(a, b)).second) << "pair listed twice";
    }
  }
  return pairs;
}

// Pairs with an owned grain that overlap now.
PairSet touching_pairs(const Particles& g) {
  PairSet pairs;
  for (std::size_t i = 0; i < g.owned(); ++i) {
    for (std::size_t j = i + 1; j < g.size(); ++j) {
      const double reach = g.radius[i] + g.radius[j];
      if ((g.position[i] - g.position[j]).squaredNorm() < reach * reach) {
        pairs.emplace(std::min(g.id[i], g.id[j]), std::max(g.id[i], g.id[j]));
      }
    }
  }
  return pairs;
}

TEST(HotSkin, CellListFindsExactlyTheBruteForcePairs) {
  for (unsigned seed : {1u, 2u}) {
    const Particles g = cloud(3000, 400, seed);
    NeighborList cells(kSkin, PairSearch::kCellList), brute(kSkin, PairSearch::kBruteForce),
        plain(kSkin, PairSearch::kCellList);
    cells.set_hot_grains(every_tenth_hot(g.size()), kHotSkin);
    brute.set_hot_grains(every_tenth_hot(g.size()), kHotSkin);
    cells.rebuild(g);
    brute.rebuild(g);
    plain.rebuild(g);
    const PairSet found = pairs_of(cells, g), expected = pairs_of(brute, g);
    EXPECT_EQ(found, expected) << "seed " << seed;
    EXPECT_GT(found.size(), pairs_of(plain, g).size());  // the hot grains reach further
  }
}

// Each grain moved in a random direction by just under half its own skin: the list must still
// hold every pair that touches, and no grain has used its skin up; one hot grain moved just
// over half the hot skin has.
TEST(HotSkin, NoPairTouchesUnlistedWhileEveryGrainMovedLessThanHalfItsSkin) {
  Particles g = cloud(3000, 0, 7);
  NeighborList list(kSkin, PairSearch::kCellList);
  list.set_hot_grains(every_tenth_hot(g.size()), kHotSkin);
  list.rebuild(g);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  for (std::size_t i = 0; i < g.size(); ++i) {
    const Vec3 direction = Vec3(normal(rng), normal(rng), normal(rng)).normalized();
    g.position[i] += 0.499 * list.skin_of(i) * direction;
  }
  EXPECT_FALSE(list.motion_since_build(g).skin_used_up);
  const PairSet listed = pairs_of(list, g), touching = touching_pairs(g);
  ASSERT_GT(touching.size(), 500u);
  for (const auto& pair : touching) {
    EXPECT_TRUE(listed.count(pair)) << "grains " << pair.first << ", " << pair.second;
  }
  g.position[10] += Vec3(0.51 * kHotSkin, 0, 0);
  EXPECT_TRUE(list.motion_since_build(g).skin_used_up);
}

// The first half kick with the motion check and the forces' restart fused into it: the motion
// it gauges is motion_since_build's after the drift (one hot grain moved past half the hot skin
// uses it up), and every owned grain leaves with its weight alone, ghosts untouched.
TEST(HotSkin, FusedKickGaugesTheMotionAndRestartsTheForces) {
  Particles g = cloud(2000, 200, 11);
  NeighborList list(kSkin, PairSearch::kCellList);
  list.set_hot_grains(every_tenth_hot(g.size()), kHotSkin);
  list.rebuild(g);
  const double dt = 1e-3;
  for (std::size_t i = 0; i < g.size(); ++i) {
    g.velocity[i] = Vec3(0.3 * kSkin / dt, 0, 0);  // a drift of 0.3 skins
    g.force[i] = Vec3(1e-6, 2e-6, 3e-6);
    g.torque[i] = Vec3(1e-9, 0, 0);
  }
  g.velocity[20] = Vec3(0, 0.51 * kHotSkin / dt, 0);  // hot (every tenth)
  const Vec3 gravity(0, -9.81, 0);
  MotionGauge gauge = list.motion_gauge(g.owned());
  kick_drift_and_restart_forces(g, dt, gravity, gauge);
  const ListMotion fused = gauge.motion(), after = list.motion_since_build(g);
  EXPECT_EQ(fused.max_move, after.max_move);
  EXPECT_TRUE(fused.skin_used_up);
  EXPECT_TRUE(after.skin_used_up);
  for (std::size_t i = 0; i < g.owned(); ++i) {
    ASSERT_EQ(g.force[i], g.mass[i] * gravity) << "grain " << i;
    ASSERT_EQ(g.torque[i], Vec3::Zero()) << "grain " << i;
  }
  EXPECT_EQ(g.force[g.owned()], Vec3(1e-6, 2e-6, 3e-6));  // a ghost
  // The plain grains alone moved 0.3 skins: within their half skin.
  g.velocity[20].setZero();
  list.rebuild(g);
  MotionGauge plain = list.motion_gauge(g.owned());
  kick_drift_and_restart_forces(g, dt, gravity, plain);
  EXPECT_FALSE(plain.motion().skin_used_up);
}

TEST(HotSkin, RuleFlagsTheFastAndThoseNearTheProjectile) {
  Particles g;
  g.add(0, Vec3(0, 0, 0), 5e-4, 2600);      // at rest, touching the projectile's reach
  g.add(1, Vec3(0.1, 0, 0), 5e-4, 2600);    // far, fast
  g.add(2, Vec3(0.1, 0.1, 0), 5e-4, 2600);  // far, slow
  g.velocity[1] = Vec3(0.3, 0, 0);
  g.velocity[2] = Vec3(0.2, 0, 0);
  ProjectileState p = ProjectileState::make(0.01, 7865.0);
  p.position = Vec3(0, 0.0075, 0);
  p.velocity = Vec3(0, -1.0, 0);
  // Speed threshold 1 m/s / 4; reach R_p + hot skin + 4 r_max = 5 + 0.4 + 2 mm.
  const HotGrainRule rule = hot_grain_rule(p, fastest_speed(g, p), 4.0, kHotSkin, 5e-4);
  EXPECT_DOUBLE_EQ(rule.speed_threshold, 0.25);
  EXPECT_EQ(hot_grain_flags(g, rule), (std::vector<std::uint8_t>{1, 1, 0}));
}

// A 400-grain heap packed in a 6 mm cylinder, and a 4 mm steel sphere 2 mm above it at 3 m/s.
struct StruckHeap {
  ContactModel model = testing::uniform_model(kSand, testing::kSteel, {0.6, 0.5, 0.3});
  ContainerWalls walls{0.0, 6e-3, std::nullopt};
  Particles grains;
  std::vector<PairContactRecord> contacts;
  ProjectileState projectile = ProjectileState::make(4e-3, 7865.0);
};

StruckHeap struck_heap(const SimulationSettings& s) {
  StruckHeap heap;
  Simulation packed(testing::loose_lattice_heap(), heap.walls, heap.model, s);
  packed.run(10000);
  double top = 0.0;
  for (std::size_t i = 0; i < packed.grains().size(); ++i) {
    top = std::max(top, packed.grains().position[i].y() + packed.grains().radius[i]);
  }
  heap.grains = packed.grains();
  heap.contacts = packed.active_contacts();
  heap.projectile.position = Vec3(0, top + 2.05e-3, 0);
  heap.projectile.velocity = Vec3(0, -3.0, 0);
  return heap;
}

// A 400-grain heap packed, then struck at 3 m/s by a 4 mm sphere: with hot skins (factor 4) the
// list is rebuilt far less often than with one skin, and the grains follow the trajectory of a
// run whose lists are rebuilt every step (no list can miss a contact there), to rounding. The
// grains keep their storage order (no re-sort), so only a missed or spurious contact could part
// them: by 1e-12 of a grain radius.
TEST(HotSkin, AnImpactFollowsTheRunThatRebuildsEveryStep) {
  SimulationSettings s = testing::settings(0.1 * rayleigh_time(0.3e-3, kSand), 500.0, kSkin);
  s.sort_every_rebuilds = 0;
  const StruckHeap heap = struck_heap(s);
  const ProjectileState& p = heap.projectile;
  const auto strike = [&](double hot_factor, bool every_step) {
    SimulationSettings t = s;
    t.hot_skin_factor = hot_factor;
    t.rebuild_every_step = every_step;
    Simulation sim(heap.grains, heap.walls, heap.model, t);
    sim.resume(heap.contacts);
    sim.set_projectile(p);
    sim.run(4000);
    return sim;
  };
  const Simulation plain = strike(1.0, false), hot = strike(4.0, false), exact = strike(1.0, true);
  ASSERT_LT(hot.projectile().position.y(), p.position.y() - 2.5e-3);  // it went into the heap
  EXPECT_LT(3 * hot.list_rebuilds(), plain.list_rebuilds());
  const double tolerance = 1e-12 * 5e-4;
  for (std::size_t i = 0; i < exact.grains().size(); ++i) {
    ASSERT_EQ(hot.grains().id[i], exact.grains().id[i]);
    EXPECT_LT((hot.grains().position[i] - exact.grains().position[i]).norm(), tolerance) << i;
    EXPECT_LT((plain.grains().position[i] - exact.grains().position[i]).norm(), tolerance) << i;
  }
  EXPECT_LT((hot.projectile().position - exact.projectile().position).norm(), tolerance);
}

// A checkpoint is taken right after a list build (checkpoint.hpp); its resume builds the lists
// again from the same positions, and must give every grain the skin the run gave it, though the
// run chose from the half-step velocities and the checkpoint holds the end-of-step ones. Two
// resumes of one checkpoint, taken mid-impact: one, whose stored flags were all set (a choice the
// rule would not make, and a safe one), must keep them, not choose again; the other, as stored,
// must follow the uninterrupted run to the last bit.
TEST(HotSkin, AResumeKeepsTheSkinsOfTheRunItContinues) {
  SimulationSettings s = testing::settings(0.1 * rayleigh_time(0.3e-3, kSand), 500.0, kSkin);
  s.hot_skin_factor = 4.0;
  const StruckHeap heap = struck_heap(s);
  const ContactModel& model = heap.model;
  const ContainerWalls& walls = heap.walls;
  Simulation run(heap.grains, walls, model, s);
  run.resume(heap.contacts);
  run.set_projectile(heap.projectile);
  run.run(1500);
  const std::int64_t before = run.list_rebuilds();
  while (run.list_rebuilds() == before) run.run(1);
  Particles stored = run.grains();
  stored.drop_ghosts();
  const std::vector<PairContactRecord> records = run.active_contacts();
  const SimulationCounters counters = run.counters();
  std::size_t hot = 0;
  for (std::uint8_t h : stored.hot_skin) hot += h;
  ASSERT_GT(hot, 0u) << "no grain is hot mid-impact";
  ASSERT_LT(hot, stored.size()) << "every grain is hot: the altered flags would change nothing";

  const auto resume = [&](const Particles& grains) {
    Simulation sim(grains, walls, model, s);
    sim.set_projectile(run.projectile(), Simulation::ProjectileContacts::kInState);
    sim.resume_at_rebuild(records, counters, true);
    return sim;
  };
  Particles all_hot = stored;
  all_hot.hot_skin.assign(all_hot.size(), 1);
  Simulation altered = resume(all_hot);
  altered.run(1);
  ASSERT_EQ(altered.list_rebuilds(), counters.list_rebuilds) << "a second build in one step";
  for (std::size_t i = 0; i < altered.grains().owned(); ++i) {
    ASSERT_DOUBLE_EQ(altered.neighbors().skin_of(i), kHotSkin) << "grain " << i << " chosen again";
  }

  Simulation resumed = resume(stored);
  run.run(2000);
  resumed.run(2000);
  ASSERT_GT(resumed.list_rebuilds(), counters.list_rebuilds + 1);
  ASSERT_EQ(resumed.list_rebuilds(), run.list_rebuilds());
  for (std::size_t i = 0; i < run.grains().owned(); ++i) {
    ASSERT_EQ(resumed.grains().id[i], run.grains().id[i]);
    EXPECT_EQ(resumed.grains().position[i], run.grains().position[i]) << "grain " << i;
  }
  EXPECT_EQ(resumed.projectile().position, run.projectile().position);
}

}  // namespace
}  // namespace crater
