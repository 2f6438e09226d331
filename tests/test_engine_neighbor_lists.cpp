// Neighbour search and contact history: the cell list finds exactly the pairs an O(N²) search
// finds, and histories survive rebuilds and re-sorting (the same trajectory either way).
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <set>
#include <tuple>
#include <utility>

#include "crater/admission/time_step.hpp"
#include "crater/neighbor/neighbor_list.hpp"
#include "engine_test_support.hpp"

namespace crater {
namespace {

using testing::kSand;

// A polydisperse cloud (diameters 0.6–1.4 mm, overlaps allowed) in a 1 cm box.
Particles random_polydisperse_cloud(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> pos(0.0, 0.01), diameter(6e-4, 1.4e-3);
  Particles g;
  for (int i = 0; i < n; ++i)
    g.add(i, Vec3(pos(rng), pos(rng), pos(rng)), 0.5 * diameter(rng), 2600);
  return g;
}

std::set<std::pair<std::int64_t, std::int64_t>> pairs_of(const NeighborList& list,
                                                         const Particles& g) {
  std::set<std::pair<std::int64_t, std::int64_t>> pairs;
  for (std::size_t i = 0; i < g.size(); ++i) {
    for (std::size_t k = list.offset[i]; k < list.offset[i + 1]; ++k) {
      const auto a = g.id[i], b = g.id[list.partner[k]];
      EXPECT_TRUE(pairs.emplace(std::min(a, b), std::max(a, b)).second) << "pair listed twice";
    }
  }
  return pairs;
}

TEST(NeighborList, CellListFindsExactlyTheBruteForcePairs) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const Particles g = random_polydisperse_cloud(3000, seed);
    for (double skin : {0.0, 1e-4, 3e-4}) {
      NeighborList cells(skin, PairSearch::kCellList), brute(skin, PairSearch::kBruteForce);
      cells.rebuild(g);
      brute.rebuild(g);
      const auto found = pairs_of(cells, g), expected = pairs_of(brute, g);
      EXPECT_GT(expected.size(), 1000u);
      EXPECT_EQ(found, expected) << "seed " << seed << ", skin " << skin;
    }
  }
}

// A small polydisperse heap poured into a container with friction and rolling resistance, so
// that many contacts carry tangential and rolling history across rebuilds.
Simulation pour(PairSearch search, bool rebuild_every_step, int sort_every) {
  const Particles g = testing::loose_lattice_heap();
  // Strong gravity packs the heap within a few thousand steps.
  SimulationSettings s = testing::settings(0.1 * rayleigh_time(0.3e-3, kSand), 500.0, 1e-4);
  s.search = search;
  s.rebuild_every_step = rebuild_every_step;
  s.sort_every_rebuilds = sort_every;
  const ContactModel model = testing::uniform_model(kSand, testing::kSteel, {0.6, 0.5, 0.3});
  return Simulation(g, ContainerWalls{0.0, 6e-3, std::nullopt}, model, s);
}

std::vector<Vec3> positions_by_id(const Particles& g) {
  std::vector<Vec3> x(g.size());
  for (std::size_t i = 0; i < g.size(); ++i) x[static_cast<std::size_t>(g.id[i])] = g.position[i];
  return x;
}

// The packed heap continued under other list settings, from its saved state and histories.
Simulation continue_with(const Simulation& packed, PairSearch search, bool rebuild_every_step,
                         int sort_every) {
  SimulationSettings s = packed.settings();
  s.search = search;
  s.rebuild_every_step = rebuild_every_step;
  s.sort_every_rebuilds = sort_every;
  Simulation sim(packed.grains(), packed.walls(), packed.model(), s);
  sim.resume(packed.active_contacts());
  return sim;
}

double largest_difference(const Particles& a, const Particles& b) {
  const auto xa = positions_by_id(a), xb = positions_by_id(b);
  double worst = 0.0;
  for (std::size_t i = 0; i < xa.size(); ++i) worst = std::max(worst, (xa[i] - xb[i]).norm());
  return worst;
}

TEST(ContactHistory, SurvivesRebuildsAndResorting) {
  Simulation packed = pour(PairSearch::kCellList, false, 20);
  packed.run(10000);
  ASSERT_GT(packed.active_contacts().size(), 200u);  // history really is in play
  Simulation by_skin = continue_with(packed, PairSearch::kCellList, false, 20);
  Simulation every_step = continue_with(packed, PairSearch::kCellList, true, 0);
  Simulation brute = continue_with(packed, PairSearch::kBruteForce, false, 3);
  const int steps = 400;
  packed.run(steps);
  by_skin.run(steps);
  every_step.run(steps);
  brute.run(steps);
  ASSERT_EQ(every_step.list_rebuilds(), steps + 1);
  ASSERT_GT(brute.list_rebuilds(), 2);
  // Only the order of summation differs, so all agree to rounding: 1e-12 of a grain radius
  // (the grains move about 1e-5 of a radius per step here).
  const double tolerance = 1e-12 * 5e-4;
  EXPECT_LT(largest_difference(packed.grains(), by_skin.grains()), tolerance);
  EXPECT_LT(largest_difference(packed.grains(), every_step.grains()), tolerance);
  EXPECT_LT(largest_difference(packed.grains(), brute.grains()), tolerance);
}

// The Morton storage order (spatial_order.hpp) only changes the order of summation too.
TEST(ContactHistory, MortonOrderGivesTheSameTrajectory) {
  Simulation packed = pour(PairSearch::kCellList, false, 20);
  packed.run(10000);
  SimulationSettings s = packed.settings();
  s.sort_every_rebuilds = 1;  // re-sorted at every build
  s.spatial_order = SpatialOrder::kMorton;
  Simulation resorted(packed.grains(), packed.walls(), packed.model(), s);
  resorted.resume(packed.active_contacts());
  const int steps = 400;
  packed.run(steps);
  resorted.run(steps);
  ASSERT_GT(resorted.list_rebuilds(), 2);
  EXPECT_LT(largest_difference(packed.grains(), resorted.grains()), 1e-12 * 5e-4);
}

// A rebuild after the grains were shuffled (as a sort or a migration reorders them) carries every
// history over by the grains' ids, each pair's exactly as a record would hand it over: taken as
// seen from the smaller id, the records before and after must be equal, bit for bit. Each pair
// gets a distinct history, so a lost, swapped or unflipped one shows.
TEST(NeighborList, RebuildCarryingKeepsEveryHistoryAcrossAShuffle) {
  Particles g = random_polydisperse_cloud(800, 5);
  NeighborList list(1e-4);
  list.rebuild(g);
  ASSERT_GT(list.pair_count(), 1000u);
  for (std::size_t k = 0; k < list.pair_count(); ++k) {
    const double tag = static_cast<double>(k);
    if (k % 3 == 0) continue;  // listed, not touching: no springs, no record
    list.start_contact(k, {Vec3(1.0 + tag, -2.0 * tag, 0.5), Vec3(0.0, 3.0 + tag, -1.0)});
  }
  const auto before = list.active_contacts(g);
  ASSERT_EQ(before.size(), list.pair_count() - (list.pair_count() + 2) / 3);
  std::vector<std::size_t> order(g.size());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), std::mt19937_64(9));
  g.permute(order);
  list.rebuild_carrying(g, {});
  auto after = list.active_contacts(g);
  const auto by_pair = [](const PairContactRecord& a, const PairContactRecord& b) {
    return std::tie(a.id_a, a.id_b) < std::tie(b.id_a, b.id_b);
  };
  auto expected = before;
  std::sort(expected.begin(), expected.end(), by_pair);
  std::sort(after.begin(), after.end(), by_pair);
  ASSERT_EQ(after.size(), expected.size());
  for (std::size_t r = 0; r < after.size(); ++r) {
    ASSERT_EQ(after[r].id_a, expected[r].id_a);
    ASSERT_EQ(after[r].id_b, expected[r].id_b);
    EXPECT_EQ(after[r].history.shear, expected[r].history.shear) << r;
    EXPECT_EQ(after[r].history.rolling, expected[r].history.rolling) << r;
  }
}

// Springs are held for touching pairs only: a contact that ends gives its slot to the next that
// starts (with springs at zero, whatever the slot held), and a build lays the remaining ones out
// in row order, one per touching pair, each with its own springs.
TEST(NeighborList, SpringsAreHeldForTouchingPairsOnly) {
  Particles g = random_polydisperse_cloud(800, 5);
  NeighborList list(1e-4);
  list.rebuild(g);
  ASSERT_GT(list.pair_count(), 100u);
  EXPECT_TRUE(list.springs.empty());
  for (std::size_t k = 0; k < list.pair_count(); k += 2) {
    list.start_contact(k, {Vec3(static_cast<double>(k), 0, 0), Vec3(0, 1, 0)});
  }
  const std::size_t held = list.springs.size();
  list.end_contact(0);
  EXPECT_FALSE(list.touching(0));
  list.start_contact(1);
  EXPECT_EQ(list.springs.size(), held);  // the ended contact's slot
  EXPECT_EQ(list.history(1).shear, Vec3::Zero());
  EXPECT_EQ(list.history(1).rolling, Vec3::Zero());
  list.rebuild(g);  // the same grains in the same order: histories carried row by row
  std::size_t touching = 0;
  std::uint32_t previous = 0;
  for (std::size_t k = 0; k < list.pair_count(); ++k) {
    if (!list.touching(k)) continue;
    if (touching > 0) {
      EXPECT_GT(list.spring_of[k], previous) << k;
    }
    previous = list.spring_of[k];
    ++touching;
    const Vec3 shear = k % 2 == 1 ? Vec3::Zero() : Vec3(static_cast<double>(k), 0, 0);
    EXPECT_EQ(list.history(k).shear, shear) << k;
  }
  EXPECT_EQ(list.springs.size(), touching);
  EXPECT_FALSE(list.touching(0));
  EXPECT_TRUE(list.touching(1));
}

// Dropping the histories changes the trajectory by far more: the comparison above can fail.
TEST(ContactHistory, LosingHistoryIsDetectable) {
  Simulation packed = pour(PairSearch::kCellList, false, 20);
  packed.run(10000);
  Simulation lost = continue_with(packed, PairSearch::kCellList, false, 20);
  lost.clear_contact_histories();
  packed.run(400);
  lost.run(400);
  EXPECT_GT(largest_difference(packed.grains(), lost.grains()), 1e-3 * 5e-4);
}

}  // namespace
}  // namespace crater
