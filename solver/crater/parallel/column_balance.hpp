// Rebalancing of the column cuts by measured work, in the manner of LAMMPS' `balance shift`
// and `fix balance shift` (Plimpton et al., LAMMPS docs "balance"): along each axis that is
// cut, the cuts move to where the cumulative work of all ranks' grains reaches k/parts of the
// total. The work is counted, not timed (pair-list entries and touching contacts per grain), so
// a run's decomposition, and with it its summation order and results, does not depend on the
// machine's load; a timed weight would make two runs of the same job differ.
#pragma once

#include <cstdint>
#include <vector>

#include "crater/neighbor/neighbor_list.hpp"
#include "crater/parallel/communicator.hpp"
#include "crater/parallel/domain_decomposition.hpp"
#include "crater/state/particles.hpp"

namespace crater {

// Relative costs of one owned grain (integration, walls), one list entry scanned and one
// touching contact evaluated, in whole units so that sums over ranks are exact and every rank
// computes the same cuts. Read off crater-bench's per-step split on the paper_3x impact:
// ≈ 15 ns per grain, ≈ 3 ns per entry beyond the reach, ≈ 40 ns per contact.
struct WorkCosts {
  std::int64_t grain = 5;
  std::int64_t entry = 1;
  std::int64_t contact = 13;
};

// Work of each owned grain from its row of the last list build (list rows = owned grains);
// uniform when the list does not match the grains (before the first build).
std::vector<std::int64_t> grain_work(const Particles& grains, const NeighborList& list,
                                     const WorkCosts& costs = {});

// Largest over mean of the ranks' summed work (1 on one rank); collective.
double work_imbalance(const std::vector<std::int64_t>& work, const Communicator& comm);

// New interior cuts along `axis` (0: x, 2: z) equalising the work of the columns; collective,
// the same on every rank. Each cut stays between its old neighbours and every column keeps at
// least min_width, so that a grain crosses at most one boundary per axis and ghosts from the
// adjacent column suffice (min_width ≥ the ghost cutoff).
std::vector<double> balanced_cuts(const DomainDecomposition& domain, int axis,
                                  const Particles& grains, const std::vector<std::int64_t>& work,
                                  double min_width, const Communicator& comm);

}  // namespace crater
