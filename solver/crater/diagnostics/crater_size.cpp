#include "crater/diagnostics/crater_size.hpp"

#include <algorithm>
#include <cstddef>
#include <optional>

namespace crater {
namespace {

// Where the profile, less `offset`, first rises through zero outwards: the ring just outside
// the crossing and the crossing's radius, interpolated linearly between the two rings.
struct ZeroCrossing {
  std::size_t ring = 0;
  double radius = 0.0;
};

double level(const CraterProfile& p, std::size_t k, double offset) {
  return p.height_change[k] - offset;  // exact for offset 0: the first definitions are unchanged
}

std::optional<ZeroCrossing> zero_crossing(const CraterProfile& p, double offset) {
  for (std::size_t k = 1; k < p.radius.size(); ++k) {
    const double h0 = level(p, k - 1, offset), h1 = level(p, k, offset);
    if (h0 < 0.0 && h1 >= 0.0) {
      return ZeroCrossing{k, p.radius[k - 1] + (p.radius[k] - p.radius[k - 1]) * (-h0) / (h1 - h0)};
    }
  }
  return std::nullopt;
}

// The crest: the highest ring from `first` outwards (the first always, the others while within
// max_radius). The rings are a cell wide, so the crest is placed between them by a parabola
// through the highest ring and its neighbours, and D_c is not quantised to two cells.
double crest_radius(const CraterProfile& p, double offset, std::size_t first, double max_radius) {
  std::size_t rim = first;
  for (std::size_t k = first; k < p.radius.size() && p.radius[k] <= max_radius; ++k) {
    if (level(p, k, offset) > level(p, rim, offset)) rim = k;
  }
  double crest = p.radius[rim];
  if (rim > 0 && rim + 1 < p.radius.size()) {
    const double h0 = level(p, rim - 1, offset), h1 = level(p, rim, offset),
                 h2 = level(p, rim + 1, offset);
    const double curvature = h0 - 2.0 * h1 + h2;
    if (curvature < 0.0) {
      const double shift = std::clamp(0.5 * (h0 - h2) / curvature, -0.5, 0.5);
      crest += shift * (p.radius[rim + 1] - p.radius[rim - 1]) / 2.0;
    }
  }
  return crest;
}

// D_c by the bounded rule: 0 when the zero crossing itself lies beyond the container's bound
// (the crater fills the container and has no measurable rim).
double bounded_rim_diameter(const CraterProfile& p, double offset, const ZeroCrossing& zero,
                            double container_radius) {
  const double wall_bound = CraterSizeRule::kRimSearchContainerFraction * container_radius;
  if (zero.radius > wall_bound) return 0.0;
  const double bound = std::min(CraterSizeRule::kRimSearchZeroRadii * zero.radius, wall_bound);
  return 2.0 * crest_radius(p, offset, zero.ring, bound);
}

// The far field's height change: the area-weighted mean over the reference band.
double far_field_settlement(const CraterProfile& p, double container_radius) {
  const double inner = CraterSizeRule::kReferenceInner * container_radius;
  const double outer = CraterSizeRule::kReferenceOuter * container_radius;
  double sum = 0.0, weight = 0.0;
  for (std::size_t k = 0; k < p.radius.size(); ++k) {
    if (p.radius[k] < inner || p.radius[k] > outer) continue;
    sum += p.radius[k] * p.height_change[k];  // a ring's area grows as its radius
    weight += p.radius[k];
  }
  return weight > 0.0 ? sum / weight : 0.0;
}

}  // namespace

void crater_diameters(const CraterProfile& p, double max_radius, ImpactObservables& out) {
  out.crater_diameter = out.crater_diameter_zero = 0.0;
  const std::optional<ZeroCrossing> zero = zero_crossing(p, 0.0);
  if (!zero) return;  // no crater: the surface never dipped
  out.crater_diameter_zero = 2.0 * zero->radius;
  out.crater_diameter = 2.0 * crest_radius(p, 0.0, zero->ring, max_radius);
}

void bounded_crater_diameters(const CraterProfile& p, double container_radius,
                              ImpactObservables& out) {
  out.crater_diameter_bounded = 0.0;
  out.crater_diameter_far_field = out.crater_diameter_zero_far_field = 0.0;
  if (const std::optional<ZeroCrossing> zero = zero_crossing(p, 0.0)) {
    out.crater_diameter_bounded = bounded_rim_diameter(p, 0.0, *zero, container_radius);
  }
  out.surface_settlement = far_field_settlement(p, container_radius);
  if (const std::optional<ZeroCrossing> zero = zero_crossing(p, out.surface_settlement)) {
    out.crater_diameter_zero_far_field = 2.0 * zero->radius;
    out.crater_diameter_far_field =
        bounded_rim_diameter(p, out.surface_settlement, *zero, container_radius);
  }
}

}  // namespace crater
