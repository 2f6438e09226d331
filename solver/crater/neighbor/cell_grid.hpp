// A uniform grid of cubic cells over the grains' bounding box, filled by a counting sort.
// Cells at least as wide as the largest interaction range let a pair search look only at the
// 27 cells around each grain. The counting-sort order doubles as a spatial sort of the grains.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "crater/core/memory_footprint.hpp"
#include "crater/core/vec3.hpp"

namespace crater {

class CellGrid {
 public:
  // Bins points[0, n) into cells of edge >= min_cell_size.
  void build(const std::vector<Vec3>& points, std::size_t n, double min_cell_size);

  std::array<int, 3> cell_of(const Vec3& x) const;
  std::size_t flat_index(int cx, int cy, int cz) const {
    return (static_cast<std::size_t>(cz) * dims_[1] + static_cast<std::size_t>(cy)) * dims_[0] +
           static_cast<std::size_t>(cx);
  }
  const std::array<int, 3>& dims() const { return dims_; }

  // Indices of the points in cell c: sorted_[cell_start_[c] .. cell_start_[c + 1]).
  std::size_t cell_begin(std::size_t c) const { return cell_start_[c]; }
  std::size_t cell_end(std::size_t c) const { return cell_start_[c + 1]; }
  const std::vector<std::uint32_t>& sorted_points() const { return sorted_; }
  MemoryFootprint footprint() const { return MemoryFootprint{}.add(cell_start_).add(sorted_); }

  // Calls visit(j) for every point in the 27 cells around x.
  template <class Visit>
  void for_each_near(const Vec3& x, Visit&& visit) const {
    for_each_within(x, 1, visit);
  }
  // Calls visit(j) for every point in the (2 reach + 1)^3 cells around x: every point closer
  // to x than reach cell edges.
  template <class Visit>
  void for_each_within(const Vec3& x, int reach, Visit&& visit) const {
    const auto c = cell_of(x);
    for (int dz = -reach; dz <= reach; ++dz) {
      const int z = c[2] + dz;
      if (z < 0 || z >= dims_[2]) continue;
      for (int dy = -reach; dy <= reach; ++dy) {
        const int y = c[1] + dy;
        if (y < 0 || y >= dims_[1]) continue;
        for (int dx = -reach; dx <= reach; ++dx) {
          const int xx = c[0] + dx;
          if (xx < 0 || xx >= dims_[0]) continue;
          const std::size_t cell = flat_index(xx, y, z);
          for (std::size_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) visit(sorted_[k]);
        }
      }
    }
  }
  double cell_size() const { return cell_size_; }

 private:
  Vec3 origin_ = Vec3::Zero();
  double cell_size_ = 1.0;
  std::array<int, 3> dims_{1, 1, 1};
  std::vector<std::size_t> cell_start_;
  std::vector<std::uint32_t> sorted_;
};

}  // namespace crater
