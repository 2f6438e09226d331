#include "crater/neighbor/spatial_order.hpp"

#include <algorithm>
#include <numeric>
#include <utility>

#include "crater/neighbor/cell_grid.hpp"

namespace crater {

namespace {

// Spreads the low 21 bits of v so that two zero bits follow each (bit i moves to bit 3i).
std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

}  // namespace

std::uint64_t morton_key(std::uint32_t cx, std::uint32_t cy, std::uint32_t cz) {
  return spread_bits(cx) | spread_bits(cy) << 1 | spread_bits(cz) << 2;
}

std::vector<std::size_t> spatial_order(const std::vector<Vec3>& points, std::size_t n, double cell,
                                       SpatialOrder order) {
  CellGrid grid;
  grid.build(points, n, cell);
  const auto& rows = grid.sorted_points();  // cell rows, in-cell order kept (a counting sort)
  std::vector<std::size_t> result(rows.begin(), rows.end());
  if (order == SpatialOrder::kCellRows) return result;
  std::vector<std::pair<std::uint64_t, std::size_t>> keyed(n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto c = grid.cell_of(points[result[k]]);
    keyed[k] = {morton_key(static_cast<std::uint32_t>(c[0]), static_cast<std::uint32_t>(c[1]),
                           static_cast<std::uint32_t>(c[2])),
                result[k]};
  }
  // Stable: the cell rows' in-cell order (itself the old storage order) is kept within a cell.
  std::stable_sort(keyed.begin(), keyed.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (std::size_t k = 0; k < n; ++k) result[k] = keyed[k].second;
  return result;
}

}  // namespace crater
