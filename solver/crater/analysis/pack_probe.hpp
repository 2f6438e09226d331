// A small dense pack of elastic, frictionless grains agitated at a given speed, run through the
// production engine: nothing dissipates, so any change of the total energy is the integrator's.
#pragma once

#include <string>

#include "crater/state/scene_config.hpp"

namespace crater {

struct PackMeasurement {
  double energy_drift = 0.0;          // largest |E(t) − E(0)| / E(0) over the run
  double energy_change = 0.0;         // (E(end) − E(0)) / E(0): > 0 is energy created
  double collisions_per_grain = 0.0;  // Σ contacts × dt / T_H / grains: collisions each grain had
  double peak_overlap_ratio = 0.0;    // largest δ_n / smaller radius the engine saw
  std::string failure;                // the engine's NumericalInstability message, if it stopped
};

// About 200 grains of radii r to r + δ_max (r: the scene's smallest; δ_max: the Hertz peak
// overlap of two r-grains at `speed`) on a cubic lattice with gaps of δ_max to 3 δ_max, in a
// closed cylinder of the scene's wall material, moving in random directions at speed / 2 so
// that pairs meet at up to `speed`. It runs for `hertz_times` Hertz durations of two r-grains
// at `speed`, so that every grain collides several times whatever the stiffness and speed.
PackMeasurement elastic_pack_energy(const SceneConfig& scene, double speed, double time_step,
                                    double hertz_times);

}  // namespace crater
