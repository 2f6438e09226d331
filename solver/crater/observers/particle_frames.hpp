// Periodic particle frames (outputs.frame_interval): every grain's id, position, velocity and
// radius, gathered on rank 0 in id order and appended to the run's snapshots. io/ writes the
// snapshots as the H5MD series /particles/bed/{position,velocity}/{step,time,value} and as one
// XDMF grid per frame, so ParaView plays the impact. Off by default (interval 0): then the run
// keeps only the first frame (t = 0) and the last.
#pragma once

#include <vector>

#include "crater/observers/observer_list.hpp"
#include "crater/state/run_result.hpp"

namespace crater {

class ParticleFrames {
 public:
  explicit ParticleFrames(std::vector<ParticleSnapshot>& frames) : frames_(frames) {}
  void operator()(const Simulation& sim);  // collective

 private:
  std::vector<ParticleSnapshot>& frames_;
};

// Adds the recorder to the observers run after each step, at t = interval, 2 interval, ...
// (the frame at t = 0 is the initial state's); nothing when interval is 0.
void add_particle_frames(ObserverList& after, double interval,
                         std::vector<ParticleSnapshot>& frames);

}  // namespace crater
