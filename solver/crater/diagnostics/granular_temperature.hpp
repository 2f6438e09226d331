// Granular temperature θ = |u′|²/3 (paper's Eq. for θ), u′ = grain velocity minus the mean
// velocity of the grains in its coarse-graining cell, on the vertical x–y plane through the
// projectile's axis (cells one cell thick in z, centred on the projectile).
#pragma once

#include <vector>

#include "crater/parallel/communicator.hpp"
#include "crater/state/particles.hpp"
#include "crater/state/run_result.hpp"

namespace crater {

struct TemperatureFrame {
  std::vector<double> theta;  // m²/s², 0 in cells holding fewer than two grains
  std::vector<int> grain_count;
};

// grid: first axis x, second axis y; over the owned grains of all ranks.
TemperatureFrame granular_temperature_slice(const Particles& grains, const Grid2D& grid,
                                            double plane_z,
                                            const Communicator& comm = serial_communicator());

}  // namespace crater
