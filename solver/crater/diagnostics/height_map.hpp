// The free surface seen from above: in each vertical column of a square grid over the
// container, the top of the highest grain whose centre lies in the column.
#pragma once

#include <vector>

#include "crater/parallel/communicator.hpp"
#include "crater/state/particles.hpp"
#include "crater/state/run_result.hpp"

namespace crater {

// A square grid of columns covering a disc of the given radius about the y axis.
Grid2D column_grid(double container_radius, double cell);

// Top height per column over the owned grains of all ranks (NaN for empty columns and for
// columns whose centre is outside max_radius); values are row-major over (x, z).
std::vector<double> surface_height_map(const Particles& grains, const Grid2D& grid,
                                       double max_radius,
                                       const Communicator& comm = serial_communicator());

// The lowest top of the columns that cover the bed away from the wall (column centres within
// container_radius − wall_margin): above it the surface is not flat (the trim's height).
double lowest_column_top(const Particles& grains, double container_radius, double cell,
                         double wall_margin, const Communicator& comm = serial_communicator());

// Azimuthal average of (final − initial) about (cx, cz), in rings one cell wide.
CraterProfile azimuthal_profile(const HeightMaps& maps, double cx, double cz, double max_radius);

}  // namespace crater
