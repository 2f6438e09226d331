#include "crater/observers/particle_frames.hpp"

#include "crater/parallel/bed_distribution.hpp"

namespace crater {

void ParticleFrames::operator()(const Simulation& sim) {
  frames_.push_back(gather_snapshot(sim.comm(), sim.grains(), sim.step_count(), sim.time()));
}

void add_particle_frames(ObserverList& after, double interval,
                         std::vector<ParticleSnapshot>& frames) {
  if (interval <= 0.0) return;
  // The slack lets t = k interval, reached as a sum of steps just below it, still fire.
  after.add(Trigger::every_interval(interval, interval, 1e-12), ParticleFrames(frames));
}

}  // namespace crater
