// The order grains are stored in, re-made every few list builds (Simulation::sort_owned_grains).
// The pair loop walks grains in storage order and reads each partner's state, so the nearer in
// memory a grain's neighbours are, the more of them are still in cache. Cell rows (x fastest,
// then y, then z: the cell grid's own counting-sort order) keep the 27 cells around a grain
// within ± one z-plane of cells: at 10⁶ grains (the paper's bed, 81 × 47 cells per plane) that
// is ± 9 000 grains, a window of ≈ 2 MB that outgrows the per-core cache. A Morton (Z-order)
// curve over the same cells keeps most neighbours within a few hundred grains at any N.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "crater/core/vec3.hpp"

namespace crater {

enum class SpatialOrder { kCellRows, kMorton };

// The Morton key of cell (cx, cy, cz): their bits interleaved (x lowest), each coordinate < 2²¹.
std::uint64_t morton_key(std::uint32_t cx, std::uint32_t cy, std::uint32_t cz);

// Indices of points[0, n) in the given order over cells of edge `cell` spanning their bounding
// box: new index k holds old index order[k]. Points in one cell keep their relative order.
std::vector<std::size_t> spatial_order(const std::vector<Vec3>& points, std::size_t n, double cell,
                                       SpatialOrder order);

}  // namespace crater
