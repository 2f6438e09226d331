// What a run reports about itself rather than about the physics: the grains' sizes, the
// engine's memory, the share of grain steps that were integrated.
#pragma once

#include <cstddef>
#include <cstdint>

#include "crater/simulation.hpp"

namespace crater {

// Sizes of the grains of all ranks.
struct GrainStatistics {
  std::int64_t count = 0;
  double d_min = 0.0, d_max = 0.0, d_mean = 0.0, m_mean = 0.0;
};

// Collective.
GrainStatistics grain_statistics(const Simulation& sim);
// Bytes held by this rank's grain arrays and lists (the engine's own footprint).
std::size_t engine_memory_bytes(const Simulation& sim);
// Share of the owned grains' steps that were integrated: 1 without quiescence; collective.
double awake_fraction(const Simulation& sim);

}  // namespace crater
