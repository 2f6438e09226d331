// The grains' storage order (spatial_order.hpp): a Morton curve interleaves the cells' bits, both
// orders are permutations that keep a cell's grains together, and the Morton curve keeps more
// of a grain's neighbours near it in memory than cell rows do (the reason it exists).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <numeric>

#include "crater/neighbor/cell_grid.hpp"
#include "crater/neighbor/spatial_order.hpp"

namespace crater {
namespace {

TEST(SpatialOrder, MortonKeyInterleavesTheCellBits) {
  EXPECT_EQ(morton_key(1, 0, 0), 1u);
  EXPECT_EQ(morton_key(0, 1, 0), 2u);
  EXPECT_EQ(morton_key(0, 0, 1), 4u);
  EXPECT_EQ(morton_key(3, 0, 0), 9u);  // bits 0 and 1 of x go to bits 0 and 3
  EXPECT_EQ(morton_key(7, 7, 7), 511u);
  EXPECT_EQ(morton_key(0, 0, 1u << 20), 1ULL << 62);  // the highest of 21 bits per axis
}

// A lattice of points, one per cell of edge 1, listed in a scrambled order.
std::vector<Vec3> scrambled_lattice(int side) {
  std::vector<Vec3> points;
  for (int z = 0; z < side; ++z)
    for (int y = 0; y < side; ++y)
      for (int x = 0; x < side; ++x) points.emplace_back(x + 0.5, y + 0.5, z + 0.5);
  std::vector<Vec3> scrambled(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) scrambled[(i * 7919) % points.size()] = points[i];
  return scrambled;
}

// Share of face-neighbour pairs of the lattice whose storage indices lie within `window`.
double neighbours_within(const std::vector<Vec3>& points, const std::vector<std::size_t>& order,
                         int side, std::size_t window) {
  std::vector<long> index_of_cell(points.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    const Vec3& x = points[order[k]];
    index_of_cell[(static_cast<long>(x.z()) * side + static_cast<long>(x.y())) * side +
                  static_cast<long>(x.x())] = static_cast<long>(k);
  }
  long near = 0, all = 0;
  for (int z = 0; z < side; ++z)
    for (int y = 0; y < side; ++y)
      for (int x = 0; x < side; ++x) {
        const long here = index_of_cell[(z * side + y) * side + x];
        const int next[3][3] = {{x + 1, y, z}, {x, y + 1, z}, {x, y, z + 1}};
        for (const auto& n : next) {
          if (n[0] >= side || n[1] >= side || n[2] >= side) continue;
          ++all;
          near += std::labs(index_of_cell[(n[2] * side + n[1]) * side + n[0]] - here) <=
                  static_cast<long>(window);
        }
      }
  return static_cast<double>(near) / static_cast<double>(all);
}

TEST(SpatialOrder, BothOrdersArePermutationsAndCellRowsIsTheGridsOrder) {
  const auto points = scrambled_lattice(12);
  CellGrid grid;
  grid.build(points, points.size(), 1.0);
  const auto rows = spatial_order(points, points.size(), 1.0, SpatialOrder::kCellRows);
  EXPECT_TRUE(std::equal(rows.begin(), rows.end(), grid.sorted_points().begin()));
  for (const auto order : {SpatialOrder::kCellRows, SpatialOrder::kMorton}) {
    auto sorted = spatial_order(points, points.size(), 1.0, order);
    std::sort(sorted.begin(), sorted.end());
    std::vector<std::size_t> identity(points.size());
    std::iota(identity.begin(), identity.end(), 0);
    EXPECT_EQ(sorted, identity);
  }
}

// On a 40³ lattice, cell rows put a grain's x and y neighbours within 40 indices but its z
// neighbours 1600 away: exactly 2/3 of the face pairs lie within 256. A Morton curve keeps
// z-blocks of 8 × 8 × 4 cells together (≈ 0.90 measured by hand in a few lines of Python).
TEST(SpatialOrder, MortonKeepsMoreNeighboursNearInMemoryThanCellRows) {
  const int side = 40;
  const auto points = scrambled_lattice(side);
  const auto rows = spatial_order(points, points.size(), 1.0, SpatialOrder::kCellRows);
  const auto morton = spatial_order(points, points.size(), 1.0, SpatialOrder::kMorton);
  EXPECT_NEAR(neighbours_within(points, rows, side, 256), 2.0 / 3.0, 1e-3);
  EXPECT_GT(neighbours_within(points, morton, side, 256), 0.85);
}

}  // namespace
}  // namespace crater
