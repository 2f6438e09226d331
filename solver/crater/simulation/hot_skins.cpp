// The Simulation's hot skins (SimulationSettings::hot_skin_factor; docs/engine.md, "Neighbour
// lists"): during an impact, the grains near the projectile or fast get a skin f times thicker at
// each list build. The choice is made for the owned grains and kept with them
// (Particles::hot_skin), so that ghosts bring their owners' choice and a checkpoint's resume
// builds the lists of the run it continues.
#include <algorithm>

#include "crater/neighbor/hot_grains.hpp"
#include "crater/simulation/simulation.hpp"

namespace crater {

double Simulation::hot_skin() const { return settings_.hot_skin_factor * settings_.skin; }

bool Simulation::hot_skins_on() const {
  return settings_.hot_skin_factor > 1.0 && projectile_.active;
}

// The owned grains' flags for the build that follows (neighbor/hot_grains.hpp), kept in the
// grains' hot_skin field: the ghosts built next carry them to the other ranks, and a checkpoint
// keeps them for its resume. Called with the ghosts dropped.
void Simulation::choose_hot_grains() {
  if (!hot_skins_on()) {
    grains_.hot_skin.assign(grains_.size(), 0);
    return;
  }
  double r_max = 0.0;
  for (double r : grains_.radius) r_max = std::max(r_max, r);
  double fastest[2] = {fastest_speed(grains_, projectile_), r_max};
  comm_.max(fastest, 2);
  const HotGrainRule rule =
      hot_grain_rule(projectile_, fastest[0], settings_.hot_skin_factor, hot_skin(), fastest[1]);
  grains_.hot_skin = hot_grain_flags(grains_, rule);
}

// The pair list's skins from the flags of the owned grains and ghosts.
void Simulation::apply_hot_grains() {
  if (hot_skins_on()) {
    neighbors_.set_hot_grains(grains_.hot_skin, hot_skin());
  } else {
    neighbors_.set_hot_grains({}, 0.0);
  }
}

}  // namespace crater
