#include "crater/diagnostics/granular_temperature.hpp"

#include <algorithm>
#include <cmath>

namespace crater {

// Per cell the sums n, Σu (3 components) and Σ|u|² are accumulated (and summed over ranks);
// then θ = (⟨|u|²⟩ − |⟨u⟩|²) / 3.
TemperatureFrame granular_temperature_slice(const Particles& grains, const Grid2D& g, double plane_z,
                                            const Communicator& comm) {
  const std::size_t cells = static_cast<std::size_t>(g.nx) * g.ny;
  constexpr std::size_t kSums = 5;
  std::vector<double> sums(kSums * cells, 0.0);
  const double half = 0.5 * g.cell;
  for (std::size_t i = 0; i < grains.owned(); ++i) {
    const Vec3& x = grains.position[i];
    if (std::abs(x.z() - plane_z) > half) continue;
    const int cx = static_cast<int>(std::floor((x.x() - g.origin_u) / g.cell));
    const int cy = static_cast<int>(std::floor((x.y() - g.origin_v) / g.cell));
    if (cx < 0 || cy < 0 || cx >= g.nx || cy >= g.ny) continue;
    double* cell = &sums[kSums * (static_cast<std::size_t>(cy) * g.nx + cx)];
    const Vec3& u = grains.velocity[i];
    cell[0] += 1.0;
    cell[1] += u.x();
    cell[2] += u.y();
    cell[3] += u.z();
    cell[4] += u.squaredNorm();
  }
  comm.sum(sums.data(), sums.size());
  TemperatureFrame f;
  f.grain_count.assign(cells, 0);
  f.theta.assign(cells, 0.0);
  for (std::size_t c = 0; c < cells; ++c) {
    const double* cell = &sums[kSums * c];
    const double n = cell[0];
    f.grain_count[c] = static_cast<int>(std::llround(n));
    if (n < 2.0) continue;
    const Vec3 mean = Vec3(cell[1], cell[2], cell[3]) / n;
    f.theta[c] = std::max(0.0, cell[4] / n - mean.squaredNorm()) / 3.0;  // clamp round-off
  }
  return f;
}

}  // namespace crater
