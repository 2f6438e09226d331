#include "crater/diagnostics/height_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace crater {

Grid2D column_grid(double container_radius, double cell) {
  Grid2D g;
  g.cell = cell;
  g.nx = g.ny = static_cast<int>(std::ceil(2.0 * container_radius / cell));
  g.origin_u = g.origin_v = -0.5 * cell * g.nx;
  return g;
}

std::vector<double> surface_height_map(const Particles& grains, const Grid2D& g, double max_radius,
                                       const Communicator& comm) {
  std::vector<double> top(static_cast<std::size_t>(g.nx) * g.ny, -INFINITY);
  for (std::size_t i = 0; i < grains.owned(); ++i) {
    const Vec3& x = grains.position[i];
    const int cx = static_cast<int>(std::floor((x.x() - g.origin_u) / g.cell));
    const int cz = static_cast<int>(std::floor((x.z() - g.origin_v) / g.cell));
    if (cx < 0 || cz < 0 || cx >= g.nx || cz >= g.ny) continue;
    double& t = top[static_cast<std::size_t>(cz) * g.nx + cx];
    t = std::max(t, x.y() + grains.radius[i]);
  }
  comm.max(top.data(), top.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int cz = 0; cz < g.ny; ++cz) {
    for (int cx = 0; cx < g.nx; ++cx) {
      const double u = g.origin_u + (cx + 0.5) * g.cell, v = g.origin_v + (cz + 0.5) * g.cell;
      double& t = top[static_cast<std::size_t>(cz) * g.nx + cx];
      if (std::isinf(t) || u * u + v * v > max_radius * max_radius) t = nan;
    }
  }
  return top;
}

CraterProfile azimuthal_profile(const HeightMaps& maps, double cx, double cz, double max_radius) {
  const Grid2D& g = maps.grid;
  const auto rings = static_cast<std::size_t>(std::ceil(max_radius / g.cell));
  std::vector<double> sum(rings, 0.0);
  std::vector<int> count(rings, 0);
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * g.nx + i;
      if (std::isnan(maps.initial[k]) || std::isnan(maps.final[k])) continue;
      const double du = g.origin_u + (i + 0.5) * g.cell - cx;
      const double dv = g.origin_v + (j + 0.5) * g.cell - cz;
      const auto ring = static_cast<std::size_t>(std::sqrt(du * du + dv * dv) / g.cell);
      if (ring >= rings) continue;
      sum[ring] += maps.final[k] - maps.initial[k];
      ++count[ring];
    }
  }
  CraterProfile p;
  p.centre_x = cx;
  p.centre_z = cz;
  for (std::size_t r = 0; r < rings; ++r) {
    if (count[r] == 0) continue;
    p.radius.push_back((static_cast<double>(r) + 0.5) * g.cell);
    p.height_change.push_back(sum[r] / count[r]);
  }
  return p;
}

double lowest_column_top(const Particles& grains, double container_radius, double cell,
                         double wall_margin, const Communicator& comm) {
  const Grid2D grid = column_grid(container_radius, cell);
  const std::vector<double> tops =
      surface_height_map(grains, grid, container_radius - wall_margin, comm);
  double lowest = std::numeric_limits<double>::infinity();
  for (double t : tops) {
    if (!std::isnan(t)) lowest = std::min(lowest, t);
  }
  return lowest;
}

}  // namespace crater
