#include "crater/observers/temperature_sampler.hpp"

#include "crater/diagnostics/granular_temperature.hpp"

namespace crater {

void TemperatureSampler::operator()(const Simulation& sim) {
  const double plane_z = sim.projectile().position.z();
  const TemperatureFrame f =
      granular_temperature_slice(sim.grains(), slices_.grid, plane_z, sim.comm());
  slices_.step.push_back(sim.step_count());
  slices_.time.push_back(sim.time());
  slices_.theta.push_back(f.theta);
  slices_.grain_count.push_back(f.grain_count);
  slices_.plane_z = plane_z;
  if (on_frame_) on_frame_(slices_, slices_.time.size() - 1);
}

}  // namespace crater
