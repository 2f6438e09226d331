#include "crater/neighbor/cell_grid.hpp"

#include <algorithm>
#include <cmath>

namespace crater {

void CellGrid::build(const std::vector<Vec3>& points, std::size_t n, double min_cell_size) {
  Vec3 lo = Vec3::Constant(0.0), hi = Vec3::Constant(0.0);
  if (n > 0) {
    lo = hi = points[0];
    for (std::size_t i = 1; i < n; ++i) {
      lo = lo.cwiseMin(points[i]);
      hi = hi.cwiseMax(points[i]);
    }
  }
  cell_size_ = min_cell_size;
  origin_ = lo;
  // Cap the cell count so a single far-flung grain cannot make the grid huge.
  constexpr double kMaxCellsPerAxis = 4096.0;
  for (int a = 0; a < 3; ++a) {
    const double cells = std::floor((hi[a] - lo[a]) / cell_size_) + 1.0;
    dims_[a] = static_cast<int>(std::clamp(cells, 1.0, kMaxCellsPerAxis));
  }
  const std::size_t total = static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2];
  std::vector<std::size_t> cell_of_point(n);
  cell_start_.assign(total + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = cell_of(points[i]);
    cell_of_point[i] = flat_index(c[0], c[1], c[2]);
    ++cell_start_[cell_of_point[i] + 1];
  }
  for (std::size_t c = 0; c < total; ++c) cell_start_[c + 1] += cell_start_[c];
  std::vector<std::size_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  sorted_.resize(n);
  for (std::size_t i = 0; i < n; ++i) sorted_[fill[cell_of_point[i]]++] = static_cast<std::uint32_t>(i);
}

std::array<int, 3> CellGrid::cell_of(const Vec3& x) const {
  std::array<int, 3> c{};
  for (int a = 0; a < 3; ++a) {
    const double f = std::floor((x[a] - origin_[a]) / cell_size_);
    c[a] = static_cast<int>(std::clamp(f, 0.0, static_cast<double>(dims_[a] - 1)));
  }
  return c;
}

}  // namespace crater
