#include "crater/diagnostics/granular_temperature.hpp"

#include <cmath>

namespace crater {

TemperatureFrame granular_temperature_slice(const Particles& grains, const Grid2D& g, double plane_z) {
  const std::size_t cells = static_cast<std::size_t>(g.nx) * g.ny;
  std::vector<Vec3> sum_u(cells, Vec3::Zero());
  std::vector<double> sum_u2(cells, 0.0);
  TemperatureFrame f;
  f.grain_count.assign(cells, 0);
  f.theta.assign(cells, 0.0);
  const double half = 0.5 * g.cell;
  for (std::size_t i = 0; i < grains.size(); ++i) {
    const Vec3& x = grains.position[i];
    if (std::abs(x.z() - plane_z) > half) continue;
    const int cx = static_cast<int>(std::floor((x.x() - g.origin_u) / g.cell));
    const int cy = static_cast<int>(std::floor((x.y() - g.origin_v) / g.cell));
    if (cx < 0 || cy < 0 || cx >= g.nx || cy >= g.ny) continue;
    const std::size_t c = static_cast<std::size_t>(cy) * g.nx + cx;
    sum_u[c] += grains.velocity[i];
    sum_u2[c] += grains.velocity[i].squaredNorm();
    ++f.grain_count[c];
  }
  for (std::size_t c = 0; c < cells; ++c) {
    const int n = f.grain_count[c];
    if (n < 2) continue;
    const Vec3 mean = sum_u[c] / n;
    // ⟨|u − ū|²⟩ = ⟨|u|²⟩ − |ū|²; clamp round-off below zero.
    f.theta[c] = std::max(0.0, sum_u2[c] / n - mean.squaredNorm()) / 3.0;
  }
  return f;
}

}  // namespace crater
