#include "crater/parallel/column_balance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace crater {

std::vector<std::int64_t> grain_work(const Particles& grains, const NeighborList& list,
                                     const WorkCosts& costs) {
  const std::size_t n = grains.owned();
  std::vector<std::int64_t> work(n, costs.grain);
  if (list.offset.size() != n + 1) return work;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = list.offset[i]; k < list.offset[i + 1]; ++k) {
      work[i] += list.touching(k) ? costs.contact : costs.entry;
    }
  }
  return work;
}

double work_imbalance(const std::vector<std::int64_t>& work, const Communicator& comm) {
  std::vector<std::int64_t> per_rank(static_cast<std::size_t>(comm.size()), 0);
  for (std::int64_t w : work) per_rank[static_cast<std::size_t>(comm.rank())] += w;
  comm.sum(per_rank.data(), per_rank.size());
  std::int64_t total = 0, largest = 0;
  for (std::int64_t w : per_rank) {
    total += w;
    largest = std::max(largest, w);
  }
  if (total == 0) return 1.0;
  return static_cast<double>(largest) * comm.size() / static_cast<double>(total);
}

namespace {

constexpr int kBins = 2048;

// The grains' extent along the axis over all ranks.
void global_extent(const Particles& g, int axis, const Communicator& comm, double& lo, double& hi) {
  double ext[2] = {-std::numeric_limits<double>::infinity(),
                   -std::numeric_limits<double>::infinity()};
  for (std::size_t i = 0; i < g.owned(); ++i) {
    ext[0] = std::max(ext[0], -g.position[i][axis]);
    ext[1] = std::max(ext[1], g.position[i][axis]);
  }
  comm.max(ext, 2);
  lo = -ext[0];
  hi = ext[1];
}

}  // namespace

std::vector<double> balanced_cuts(const DomainDecomposition& domain, int axis,
                                  const Particles& grains, const std::vector<std::int64_t>& work,
                                  double min_width, const Communicator& comm) {
  const std::vector<double> old = domain.interior_cuts(axis);
  const int parts = domain.parts(axis);
  if (parts < 2) return old;
  double lo = 0.0, hi = 0.0;
  global_extent(grains, axis, comm, lo, hi);
  if (!(hi > lo)) return old;
  // Work histogram along the axis, summed exactly (integers) over the ranks.
  const double width = (hi - lo) / kBins;
  std::vector<std::int64_t> histogram(kBins, 0);
  for (std::size_t i = 0; i < grains.owned(); ++i) {
    const int b =
        std::clamp(static_cast<int>((grains.position[i][axis] - lo) / width), 0, kBins - 1);
    histogram[static_cast<std::size_t>(b)] += work[i];
  }
  comm.sum(histogram.data(), histogram.size());
  std::int64_t total = 0;
  for (std::int64_t h : histogram) total += h;
  std::vector<double> cuts(old.size());
  std::int64_t below = 0;  // work of the bins before b
  int b = 0;
  for (int k = 1; k < parts; ++k) {
    // The k-th quantile of the work, interpolated linearly inside its bin.
    const double target = static_cast<double>(total) * k / parts;
    while (b < kBins - 1 &&
           static_cast<double>(below + histogram[static_cast<std::size_t>(b)]) < target) {
      below += histogram[static_cast<std::size_t>(b)];
      ++b;
    }
    const double in_bin = histogram[static_cast<std::size_t>(b)] > 0
                              ? (target - static_cast<double>(below)) /
                                    static_cast<double>(histogram[static_cast<std::size_t>(b)])
                              : 0.5;
    double cut = lo + (b + std::clamp(in_bin, 0.0, 1.0)) * width;
    // Between the old neighbours (one crossing per axis) and min_width from the others.
    const std::size_t c = static_cast<std::size_t>(k - 1);
    const double floor_cut = (c > 0 ? std::max(old[c - 1], cuts[c - 1]) : lo) + min_width;
    const double ceiling_cut = c + 1 < old.size() ? old[c + 1] - min_width : hi - min_width;
    cuts[c] = floor_cut <= ceiling_cut ? std::clamp(cut, floor_cut, ceiling_cut) : old[c];
  }
  return cuts;
}

}  // namespace crater
