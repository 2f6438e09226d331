// What a run reports about itself rather than about the physics: the grains' sizes, the
// engine's memory, the share of grain steps that were integrated.
#pragma once

#include <cstddef>
#include <cstdint>

#include "crater/simulation/simulation.hpp"

namespace crater {

// Sizes of the grains of all ranks.
struct GrainStatistics {
  std::int64_t count = 0;
  double d_min = 0.0, d_max = 0.0, d_mean = 0.0, m_mean = 0.0;
};

// Collective.
GrainStatistics grain_statistics(const Simulation& sim);
// This rank's engine memory by part: the grain arrays (ghosts included), the pair arrays, the
// bookkeeping of the pair list, the projectile's and walls' lists.
struct EngineMemory {
  std::size_t owned = 0, ghosts = 0, pairs = 0;  // entries
  MemoryFootprint grain_fields, pair_arrays, list_bookkeeping, contact_lists;

  MemoryFootprint total() const {
    return MemoryFootprint{}
        .add(grain_fields)
        .add(pair_arrays)
        .add(list_bookkeeping)
        .add(contact_lists);
  }
};
EngineMemory engine_memory(const Simulation& sim);
// Share of the owned grains' steps that were integrated: 1 without quiescence; collective.
double awake_fraction(const Simulation& sim);

}  // namespace crater
