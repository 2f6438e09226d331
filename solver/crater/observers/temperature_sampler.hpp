// θ slices during an impact (docs/engine.md, "Impact"): the granular temperature in cells of
// the vertical x–y plane through the projectile's axis, one frame per outputs.field_interval.
#pragma once

#include <cstddef>
#include <functional>

#include "crater/simulation/simulation.hpp"
#include "crater/state/run_result.hpp"

namespace crater {

class TemperatureSampler {
 public:
  using FrameCallback = std::function<void(const TemperatureSlices& slices, std::size_t frame)>;
  // Frames are appended to `slices`, whose grid is set; `on_frame` (may be empty) hears of each.
  TemperatureSampler(TemperatureSlices& slices, FrameCallback on_frame)
      : slices_(slices), on_frame_(std::move(on_frame)) {}
  void operator()(const Simulation& sim);  // collective

 private:
  TemperatureSlices& slices_;
  FrameCallback on_frame_;
};

}  // namespace crater
