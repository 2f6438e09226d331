// The parallel engine against the serial one, in the same process: every rank also runs the
// serial reference, so one test body compares 1 rank with the 1, 2 or 4 ranks it is launched on
// (CTest runs it under mpirun -n 1, 2 and 4). Only the order of summation may differ.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <random>

#include "crater/admission/time_step.hpp"
#include "crater/io/bed_file.hpp"
#include "crater/mpi/mpi_communicator.hpp"
#include "crater/neighbor/pair_record_index.hpp"
#include "crater/parallel/bed_distribution.hpp"
#include "engine_test_support.hpp"

namespace crater {
namespace {

const Communicator* g_comm = nullptr;
constexpr double kContainerRadius = 6e-3;

DomainDecomposition decomposition() {
  return DomainDecomposition::grid(g_comm->size(), g_comm->rank(), kContainerRadius);
}

SimulationSettings heap_settings() {
  SimulationSettings s =
      testing::settings(0.1 * rayleigh_time(0.3e-3, testing::kSand), 500.0, 1e-4);
  s.sort_every_rebuilds = 20;
  return s;
}

ContactModel heap_model() {
  return testing::uniform_model(testing::kSand, testing::kSteel, {0.6, 0.5, 0.3});
}
ContainerWalls heap_walls() { return ContainerWalls{0.0, kContainerRadius, std::nullopt}; }

// A packed polydisperse heap with contact histories, the same on every rank: 400 grains
// poured under strong gravity (serially, deterministically) for 15000 steps.
const PreparedBed& packed_heap() {
  static const PreparedBed bed = [] {
    Simulation sim(testing::loose_lattice_heap(), heap_walls(), heap_model(), heap_settings());
    sim.run(15000);
    PreparedBed b;
    b.container = Container{2 * kContainerRadius, 0.05};
    b.contacts = sim.active_contacts();
    b.grains = sim.grains();
    b.grains.drop_ghosts();
    return b;
  }();
  return bed;
}

// Starts just above the first grain below it so that it strikes within a few dozen steps.
ProjectileState falling_projectile() {
  ProjectileState p = ProjectileState::make(4e-3, 7865);
  const Vec3 axis(0.3e-3, 0.0, -0.2e-3);
  double touch = 0.0;
  const Particles& g = packed_heap().grains;
  for (std::size_t i = 0; i < g.size(); ++i) {
    const double reach = p.radius + g.radius[i];
    const Vec3 d = g.position[i] - axis;
    const double horizontal_sq = d.x() * d.x() + d.z() * d.z();
    if (horizontal_sq < reach * reach) {
      touch = std::max(touch, g.position[i].y() + std::sqrt(reach * reach - horizontal_sq));
    }
  }
  p.position = axis + Vec3(0.0, touch + 0.01e-3, 0.0);
  p.velocity = Vec3(0.0, -0.8, 0.0);
  p.angular_velocity = Vec3(0.0, 300.0, 100.0);
  return p;
}

Simulation serial_run(const PreparedBed& bed, bool with_projectile) {
  Simulation sim(bed.grains, heap_walls(), heap_model(), heap_settings());
  sim.resume(bed.contacts);
  if (with_projectile) sim.set_projectile(falling_projectile());
  return sim;
}

Simulation parallel_run(const PreparedBed& whole, bool with_projectile,
                        double hot_skin_factor = 1.0) {
  const DomainDecomposition domain = decomposition();
  const PreparedBed part = select_owned(whole, domain);
  SimulationSettings settings = heap_settings();
  settings.hot_skin_factor = hot_skin_factor;
  Simulation sim(part.grains, heap_walls(), heap_model(), settings, *g_comm, domain);
  sim.resume(part.contacts);
  if (with_projectile) sim.set_projectile(falling_projectile());
  return sim;
}

// The whole state of a simulation on rank 0 (of its communicator), grains in id order.
PreparedBed gathered(const Simulation& sim) {
  PreparedBed part;
  part.container = Container{2 * kContainerRadius, 0.05};
  part.grains = sim.grains();
  part.grains.drop_ghosts();
  part.contacts = sim.active_contacts();
  return gather_bed(sim.comm(), part);
}

std::map<std::uint64_t, ContactHistory> by_pair(const std::vector<PairContactRecord>& records) {
  std::map<std::uint64_t, ContactHistory> m;
  for (const auto& r : records) m.emplace(pair_key(r.id_a, r.id_b), r.history);
  return m;
}

double largest_position_difference(const Particles& a, const Particles& b) {
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
    worst = std::max(worst, (a.position[i] - b.position[i]).norm());
  return worst;
}

// The projectile and every grain of the heap where the serial run has them, to rounding: 1e-9
// of the projectile's distance from the origin and of a grain radius (0.5 mm).
void expect_same_heap_trajectory(const Simulation& serial, const Simulation& parallel) {
  const Vec3 dx = parallel.projectile().position - serial.projectile().position;
  EXPECT_LT(dx.norm(), 1e-9 * serial.projectile().position.norm());
  const PreparedBed a = gathered(serial), b = gathered(parallel);
  if (g_comm->is_root()) {
    EXPECT_LT(largest_position_difference(a.grains, b.grains), 1e-9 * 5e-4);
  }
}

TEST(ParallelEngine, SameContactsAndForcesAtTheStartAndSameTrajectories) {
  const PreparedBed& heap = packed_heap();
  Simulation serial = serial_run(heap, true);
  Simulation parallel = parallel_run(heap, true);
  serial.step();
  parallel.step();
  const PreparedBed reference = gathered(serial), state = gathered(parallel);
  if (g_comm->is_root()) {
    ASSERT_EQ(state.grains.size(), reference.grains.size());
    ASSERT_EQ(state.grains.id, reference.grains.id);
    const auto contacts = by_pair(state.contacts), expected = by_pair(reference.contacts);
    ASSERT_GT(expected.size(), 200u);
    ASSERT_EQ(contacts.size(), expected.size());
    for (const auto& [key, h] : expected) {
      ASSERT_TRUE(contacts.count(key))
          << "pair " << key << " missing on " << g_comm->size() << " ranks";
      EXPECT_LT((contacts.at(key).shear - h.shear).norm(), 1e-12 * (h.shear.norm() + 1e-12));
    }
    double force_scale = 0.0, worst = 0.0;
    for (std::size_t i = 0; i < reference.grains.size(); ++i) {
      force_scale = std::max(force_scale, reference.grains.force[i].norm());
      worst = std::max(worst, (state.grains.force[i] - reference.grains.force[i]).norm());
    }
    EXPECT_LT(worst, 1e-12 * force_scale) << "forces differ beyond rounding";
  }
  EXPECT_LT((parallel.projectile().contact_force - serial.projectile().contact_force).norm(),
            1e-12 * (serial.projectile().contact_force.norm() + 1e-30));

  // A few hundred steps of the projectile ploughing into the heap: the same trajectory.
  double strongest = 0.0;
  for (int k = 0; k < 400; ++k) {
    serial.step();
    parallel.step();
    strongest = std::max(strongest, serial.projectile().contact_force.norm());
  }
  ASSERT_GT(strongest, 0.0);  // it did strike
  expect_same_heap_trajectory(serial, parallel);
}

// Hot skins (factor 4) on every rank count: the ranks flag their ghosts as the owners flag the
// grains, the ghosts reach as far as the thick skins, so the run is the serial one with one
// skin, to rounding, over 2 000 steps of the projectile ploughing into the heap.
TEST(ParallelEngine, HotSkinsKeepTheTrajectory) {
  const PreparedBed& heap = packed_heap();
  Simulation serial = serial_run(heap, true);
  Simulation parallel = parallel_run(heap, true, 4.0);
  for (int k = 0; k < 2000; ++k) {
    serial.step();
    parallel.step();
  }
  EXPECT_LT(parallel.list_rebuilds(), serial.list_rebuilds());
  expect_same_heap_trajectory(serial, parallel);
}

// A hot grain's contact across the z = 0 cut. Grain 1 (z > 0) moves at grain 0 (z < 0, at
// rest) at 0.2 m/s; 0's centre is 2.12 mm from the cut: outside the plain ghost layer of 1's rank
// (2 r + skin = 2.1 mm) but inside the thick one (2 r + 4 skin), and the pair's hot reach
// (2 r + (skin + 4 skin)/2 = 2.25 mm) spans their 2.13 mm. Grain 1 is hot (the fastest body),
// so it may move 0.2 mm before a rebuild and touches 0 after 0.13 mm: only the thick ghost layer
// gives its rank grain 0 and grain 1 its contact force. The parallel run matches the serial one.
TEST(ParallelEngine, HotSkinsReachAcrossTheCut) {
  const double r = 1e-3;
  PreparedBed pair;
  pair.grains.add(0, Vec3(0.2e-3, 2e-3, -2.12e-3), r, 2600);
  pair.grains.add(1, Vec3(0.2e-3, 2e-3, 0.01e-3), r, 2600);
  pair.grains.velocity[1] = Vec3(0.0, 0.0, -0.2);
  const double dt = 0.05 * rayleigh_time(r, testing::kSand);
  SimulationSettings s = testing::settings(dt, 0.0, 1e-4);
  s.hot_skin_factor = 4.0;
  ProjectileState resting =
      ProjectileState::make(4e-3, 7865);  // far off: only switches hot skins on
  resting.position = Vec3(0.0, 0.03, 0.0);
  auto start = [&](const Communicator& comm, const DomainDecomposition& domain) {
    const PreparedBed part = select_owned(pair, domain);
    Simulation sim(part.grains, heap_walls(), heap_model(), s, comm, domain);
    sim.resume({});
    sim.set_projectile(resting);
    return sim;
  };
  Simulation serial = start(serial_communicator(), DomainDecomposition());
  Simulation parallel = start(*g_comm, decomposition());
  const auto steps = static_cast<std::int64_t>(0.19e-3 / 0.2 / dt);
  serial.run(steps);
  parallel.run(steps);
  EXPECT_EQ(serial.list_rebuilds(), 1);  // the one at the start: the hot skin lasted
  const PreparedBed a = gathered(serial), b = gathered(parallel);
  if (g_comm->is_root()) {
    ASSERT_LT(a.grains.velocity[0].z(), -1e-3) << "grain 1 never struck grain 0";
    EXPECT_LT(largest_position_difference(a.grains, b.grains), 1e-9 * r);
  }
}

// Three grains, one resting in the gap between two others on the floor, slide in +z and settle;
// the front one (id 1) crosses the z = 0 boundary of the 2- and 4-rank decompositions (after
// about 1500 steps) while it touches the upper one (id 2), which stays behind. The new owner
// had neither grain before, so the pair's tangential and rolling history must travel with the
// migrating grain, neither dropped nor doubled: the history after the crossing and the grains'
// later motion match the serial run.
TEST(ParallelEngine, HistoryCrossesRankBoundariesWithItsGrains) {
  PreparedBed trio;
  const double r = 0.5e-3, z0 = -0.65e-3;
  const double half_gap = 1.1 * r;  // the lower grains do not touch each other
  const double lift = std::sqrt((2 * r - 1e-8) * (2 * r - 1e-8) - half_gap * half_gap);
  trio.grains.add(0, Vec3(0.2e-3, r, z0 - half_gap), r, 2600);
  trio.grains.add(1, Vec3(0.2e-3, r, z0 + half_gap), r, 2600);
  trio.grains.add(2, Vec3(0.2e-3, r + lift, z0), r, 2600);
  for (std::size_t i = 0; i < 3; ++i) trio.grains.velocity[i] = Vec3(0.0, 0.0, 0.05);
  const SimulationSettings s =
      testing::settings(0.1 * rayleigh_time(r, testing::kSand), 9.81, 1e-4);
  auto start = [&](const Communicator& comm, const DomainDecomposition& domain) {
    const PreparedBed part = select_owned(trio, domain);
    Simulation sim(part.grains, heap_walls(), heap_model(), s, comm, domain);
    sim.resume({});
    return sim;
  };
  Simulation serial = start(serial_communicator(), DomainDecomposition());
  Simulation parallel = start(*g_comm, decomposition());

  serial.run(3500);
  parallel.run(3500);
  const PreparedBed a = gathered(serial), b = gathered(parallel);
  if (g_comm->is_root()) {
    ASSERT_GT(a.grains.position[1].z(), 0.0) << "the front grain has not crossed z = 0 yet";
    ASSERT_LT(a.grains.position[2].z(), 0.0)
        << "the upper grain crossed too: no cross-boundary pair";
    const auto expected = by_pair(a.contacts), found = by_pair(b.contacts);
    const std::uint64_t crossing = pair_key(1, 2);
    ASSERT_TRUE(expected.count(crossing)) << "grains 1 and 2 no longer touch";
    ASSERT_TRUE(found.count(crossing)) << "the history of the crossing pair was dropped";
    ASSERT_EQ(found.size(), expected.size());
    const ContactHistory& h = expected.at(crossing);
    ASSERT_GT(h.shear.norm(), 0.0);
    ASSERT_GT(h.rolling.norm(), 0.0);
    EXPECT_LT((found.at(crossing).shear - h.shear).norm(), 1e-9 * h.shear.norm());
    EXPECT_LT((found.at(crossing).rolling - h.rolling).norm(), 1e-9 * h.rolling.norm());
  }
  serial.run(8500);
  parallel.run(8500);
  const PreparedBed a_end = gathered(serial), b_end = gathered(parallel);
  if (g_comm->is_root()) {
    EXPECT_LT(largest_position_difference(a_end.grains, b_end.grains), 1e-9 * r);
  }
}

// Work out of balance: the heap without the grains above a third of its height on the z < 0
// side, so the uniform columns of 2 or 4 ranks give the z > 0 ranks about three times the grains
// and contacts of the others (max/mean ≈ 1.5).
// With the cuts rebalanced at every list build (column_balance.hpp) the ranks' contact counts
// even out, and the run still follows the serial one to rounding (only summation order moves).
TEST(ParallelEngine, RebalancedColumnsEvenOutTheWorkAndKeepTheTrajectories) {
  const PreparedBed& heap = packed_heap();
  double top = 0.0;
  for (std::size_t i = 0; i < heap.grains.size(); ++i)
    top = std::max(top, heap.grains.position[i].y());
  PreparedBed lopsided = heap;
  std::vector<bool> keep(heap.grains.size());
  for (std::size_t i = 0; i < heap.grains.size(); ++i) {
    keep[i] = heap.grains.position[i].z() > 0.0 || heap.grains.position[i].y() < top / 3.0;
  }
  lopsided.grains.keep_if(keep);
  SimulationSettings s = heap_settings();
  s.rebuild_every_step = true;  // a build, and so a rebalancing, every step
  auto start = [&](const Communicator& comm, DomainDecomposition domain) {
    const PreparedBed part = select_owned(lopsided, domain);
    Simulation sim(part.grains, heap_walls(), heap_model(), s, comm, domain);
    sim.resume({});
    sim.set_projectile(falling_projectile());
    return sim;
  };
  // Largest over mean of the ranks' contact evaluations in the last step.
  auto contact_imbalance = [](const Simulation& sim) {
    double c[2] = {static_cast<double>(sim.last_contacts().contacts), 0.0};
    c[1] = c[0];
    sim.comm().max(&c[0], 1);
    sim.comm().sum(&c[1], 1);
    return c[0] / (c[1] / sim.comm().size());
  };
  Simulation serial = start(serial_communicator(), DomainDecomposition());
  Simulation fixed = start(*g_comm, decomposition());
  Simulation balanced = start(*g_comm, decomposition().with_rebalancing(1, 1.0));
  serial.run(300);
  fixed.run(300);
  balanced.run(300);
  const double before = contact_imbalance(fixed), after = contact_imbalance(balanced);
  if (g_comm->is_root()) {
    std::printf("contact evaluations, max/mean over %d ranks: fixed cuts %.3f, rebalanced %.3f\n",
                g_comm->size(), before, after);
  }
  if (g_comm->size() > 1) {
    EXPECT_GT(before, 1.2) << "the heap is not lopsided enough to test anything";
    EXPECT_LT(after, 1.0 + 0.5 * (before - 1.0)) << "rebalancing did not halve the excess work";
  }
  const PreparedBed a = gathered(serial), b = gathered(balanced);
  if (g_comm->is_root()) {
    ASSERT_EQ(a.grains.size(), b.grains.size());
    EXPECT_LT(largest_position_difference(a.grains, b.grains), 1e-9 * 5e-4);
  }
  EXPECT_LT((balanced.projectile().position - serial.projectile().position).norm(),
            1e-9 * serial.projectile().position.norm());
}

// A state saved from K ranks (through the bed file) is continued on 1 rank and matches the
// run that was never interrupted, to rounding.
TEST(ParallelEngine, RestartOnAnotherRankCountContinuesTheSameRun) {
  const PreparedBed& heap = packed_heap();
  Simulation parallel = parallel_run(heap, true);
  parallel.run(200);
  const PreparedBed saved = gathered(parallel);
  const auto path = std::filesystem::path(CRATER_BINARY_DIR) / "tests" /
                    ("restart-" + std::to_string(g_comm->size()) + "-ranks.h5");
  if (g_comm->is_root()) io::save_prepared_bed(path, saved);
  ProjectileState projectile = parallel.projectile();
  parallel.run(200);
  const PreparedBed uninterrupted = gathered(parallel);
  if (!g_comm->is_root()) return;
  const PreparedBed loaded = io::load_prepared_bed(path);
  Simulation resumed(loaded.grains, heap_walls(), heap_model(), heap_settings());
  resumed.resume(loaded.contacts);
  resumed.set_projectile(projectile,
                         Simulation::ProjectileContacts::kInState);  // its forces are saved
  resumed.run(200);
  EXPECT_LT((resumed.projectile().position - parallel.projectile().position).norm(),
            1e-9 * parallel.projectile().position.norm());
  const PreparedBed continued = gathered(resumed);
  EXPECT_LT(largest_position_difference(continued.grains, uninterrupted.grains), 1e-9 * 5e-4);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace crater

int main(int argc, char** argv) {
  crater::MpiSession mpi(&argc, &argv);
  const crater::MpiCommunicator comm;
  crater::g_comm = &comm;
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
