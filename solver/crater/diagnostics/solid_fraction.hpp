// Horizontally averaged solid fraction φ(y) of the grains whose centres lie within a central
// radius, computed exactly from sphere–plane sections: a sphere of radius r at height y_i cuts
// the plane y in a disc of area π (r² − (y − y_i)²). Integrating φ(y) over y gives the volume
// fraction, so the same profile yields the bed surface and the packing fraction φ.
#pragma once

#include <vector>

#include "crater/parallel/communicator.hpp"
#include "crater/state/particles.hpp"

namespace crater {

struct SolidFractionProfile {
  double y0 = 0.0;  // height of the first layer
  double dy = 0.0;  // layer spacing
  std::vector<double> fraction;
  double height(std::size_t k) const { return y0 + dy * static_cast<double>(k); }
};

// Over the owned grains of all ranks.
SolidFractionProfile solid_fraction_profile(const Particles& grains, double region_radius,
                                            double y_low, double y_high, double dy,
                                            const Communicator& comm = serial_communicator());

// The same about a vertical axis through (cx, cz) instead of the container's.
SolidFractionProfile solid_fraction_profile_about(const Particles& grains, double cx, double cz,
                                                  double region_radius, double y_low, double y_high,
                                                  double dy,
                                                  const Communicator& comm = serial_communicator());

// φ that a projectile striking at (cx, cz) meets: the mean of φ(y) over [surface − depth,
// surface] within region_radius of that axis, the rough top layer included (the bulk φ leaves
// out the top two large grains). The validation report takes depth = 2 D_p and region_radius = D_p
// (issue 26: the dense beds' δ lies inside the layers the bulk value excludes).
double near_surface_packing_fraction(const Particles& grains, double cx, double cz,
                                     double region_radius, double surface, double depth, double dy,
                                     const Communicator& comm = serial_communicator());

// Mean of the profile over [y_low, y_high].
double mean_solid_fraction(const SolidFractionProfile& p, double y_low, double y_high);

// The bed surface: the lowest height above y_bulk_top where φ(y) falls below half of bulk_fraction
// (PHYSICS.md's "half its bulk value" definition; robust to the grain-scale roughness).
double half_bulk_surface(const SolidFractionProfile& p, double bulk_fraction, double y_bulk_top);

}  // namespace crater
