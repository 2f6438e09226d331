#include "crater/diagnostics/run_accounting.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "crater/quiescence.hpp"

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

namespace {
template <class T>
std::size_t bytes_of(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}
}  // namespace

std::size_t engine_memory_bytes(const Simulation& sim) {
  const NeighborList& pairs = sim.neighbors();
  return sim.grains().memory_bytes() + bytes_of(pairs.offset) + bytes_of(pairs.partner) +
         bytes_of(pairs.history) + bytes_of(pairs.touching) + pairs.reference_bytes() +
         bytes_of(sim.projectile_neighbors().grains) + bytes_of(sim.wall_neighbors().grains);
}

double awake_fraction(const Simulation& sim) {
  // Installed on every rank alike (from the settings), so the reduction is collective or absent.
  const auto* quiescence = sim.hooks_of<QuiescenceTracker>();
  return quiescence ? quiescence->awake_fraction(sim.comm()) : 1.0;
}

}  // namespace crater
