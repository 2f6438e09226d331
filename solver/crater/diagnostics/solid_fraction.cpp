#include "crater/diagnostics/solid_fraction.hpp"

#include <algorithm>
#include <cmath>

namespace crater {

SolidFractionProfile solid_fraction_profile(const Particles& grains, double region_radius,
                                            double y_low, double y_high, double dy,
                                            const Communicator& comm) {
  return solid_fraction_profile_about(grains, 0.0, 0.0, region_radius, y_low, y_high, dy, comm);
}

SolidFractionProfile solid_fraction_profile_about(const Particles& grains, double cx, double cz,
                                                  double region_radius, double y_low, double y_high,
                                                  double dy, const Communicator& comm) {
  SolidFractionProfile p;
  p.y0 = y_low;
  p.dy = dy;
  const auto layers = static_cast<std::size_t>(std::max(1.0, std::ceil((y_high - y_low) / dy)) + 1);
  p.fraction.assign(layers, 0.0);
  const double region_area = M_PI * region_radius * region_radius;
  for (std::size_t i = 0; i < grains.owned(); ++i) {
    const Vec3& x = grains.position[i];
    const double du = x.x() - cx, dv = x.z() - cz;  // exact for a centre at 0: φ is unchanged
    if (du * du + dv * dv > region_radius * region_radius) continue;
    const double r = grains.radius[i];
    const double first = std::ceil((x.y() - r - y_low) / dy);
    const double last = std::floor((x.y() + r - y_low) / dy);
    for (double k = std::max(first, 0.0); k <= last && k < static_cast<double>(layers); k += 1.0) {
      const double h = y_low + k * dy - x.y();
      p.fraction[static_cast<std::size_t>(k)] += M_PI * (r * r - h * h) / region_area;
    }
  }
  comm.sum(p.fraction.data(), p.fraction.size());
  return p;
}

double mean_solid_fraction(const SolidFractionProfile& p, double y_low, double y_high) {
  double sum = 0.0;
  int count = 0;
  for (std::size_t k = 0; k < p.fraction.size(); ++k) {
    const double y = p.height(k);
    if (y < y_low || y > y_high) continue;
    sum += p.fraction[k];
    ++count;
  }
  return count > 0 ? sum / count : 0.0;
}

double half_bulk_surface(const SolidFractionProfile& p, double bulk_fraction, double y_bulk_top) {
  for (std::size_t k = 1; k < p.fraction.size(); ++k) {
    if (p.height(k) < y_bulk_top) continue;
    const double f0 = p.fraction[k - 1], f1 = p.fraction[k];
    const double half = 0.5 * bulk_fraction;
    if (f1 < half && f0 >= half) {  // interpolate the crossing inside the layer
      return p.height(k - 1) + p.dy * (f0 - half) / (f0 - f1);
    }
  }
  return p.height(p.fraction.size() - 1);
}

double near_surface_packing_fraction(const Particles& grains, double cx, double cz,
                                     double region_radius, double surface, double depth, double dy,
                                     const Communicator& comm) {
  const SolidFractionProfile p = solid_fraction_profile_about(grains, cx, cz, region_radius,
                                                              surface - depth, surface, dy, comm);
  return mean_solid_fraction(p, surface - depth, surface);
}

}  // namespace crater
