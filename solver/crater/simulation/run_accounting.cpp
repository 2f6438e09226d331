#include "crater/simulation/run_accounting.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "crater/simulation/quiescence.hpp"

namespace crater {

GrainStatistics grain_statistics(const Simulation& sim) {
  const Particles& g = sim.grains();
  double sums[3] = {0.0, 0.0, 0.0};             // count, Σd, Σm
  double extremes[2] = {-INFINITY, -INFINITY};  // −d_min, d_max
  for (std::size_t i = 0; i < g.owned(); ++i) {
    const double d = 2.0 * g.radius[i];
    sums[0] += 1.0;
    sums[1] += d;
    sums[2] += g.mass[i];
    extremes[0] = std::max(extremes[0], -d);
    extremes[1] = std::max(extremes[1], d);
  }
  sim.comm().sum(sums, 3);
  sim.comm().max(extremes, 2);
  GrainStatistics st;
  st.count = std::llround(sums[0]);
  st.d_mean = sums[1] / sums[0];
  st.m_mean = sums[2] / sums[0];
  st.d_min = -extremes[0];
  st.d_max = extremes[1];
  return st;
}

EngineMemory engine_memory(const Simulation& sim) {
  const Particles& g = sim.grains();
  const NeighborList& pairs = sim.neighbors();
  EngineMemory m;
  m.owned = g.owned();
  m.ghosts = g.ghost_count;
  m.pairs = pairs.pair_count();
  m.grain_fields = g.footprint();
  m.pair_arrays = pairs.pair_footprint();
  m.list_bookkeeping = pairs.bookkeeping_footprint();
  m.contact_lists.add(sim.projectile_neighbors().grains).add(sim.wall_neighbors().grains);
  return m;
}

double awake_fraction(const Simulation& sim) {
  // Installed on every rank alike (from the settings), so the reduction is collective or absent.
  const auto* quiescence = sim.hooks_of<QuiescenceTracker>();
  return quiescence ? quiescence->awake_fraction(sim.comm()) : 1.0;
}

}  // namespace crater
