// Plug-ins of the time step: something that takes part in every step of Simulation::step at
// fixed points, as LAMMPS' fixes do through their post_neighbor, post_force and end_of_step
// masks (Plimpton et al., LAMMPS "Modify" class) and HOOMD-blue's integration methods through
// their half-step hooks. The step itself stays the plain velocity Verlet scheme and knows no
// plug-in by name. Unlike an observer (observers/), a plug-in may change the state: it is part
// of the run's physics, so every rank installs the same ones. Far-field quiescence
// (quiescence.hpp) is the plug-in today.
#pragma once

#include <optional>

#include "crater/forces/contact_forces.hpp"
#include "crater/forces/contact_model.hpp"
#include "crater/neighbor/neighbor_list.hpp"
#include "crater/state/particles.hpp"

namespace crater {

// What a hook may read and change: this rank's grains and lists.
struct StepState {
  Particles& grains;
  NeighborList& neighbors;
  const ProjectileNeighbors& near_projectile;
  const ContactModel& model;
};

class StepHooks {
 public:
  virtual ~StepHooks() = default;
  // After each list build (migration, sorting, ghosts and the pair list done).
  virtual void lists_rebuilt(StepState&) {}
  // Before the grain–grain pair loop, ghosts current: the pairs the loop may skip (at most one
  // plug-in gives a view; none: every pair is evaluated).
  virtual std::optional<SleeperWake> pair_loop_view(const Particles&) { return std::nullopt; }
  // After the forces of x(t+dt) (the projectile's summed over ranks), before the second half
  // kick.
  virtual void forces_done(StepState&) {}
  // After the second half kick, v(t+dt); before the numerical health checks.
  virtual void kicked(StepState&) {}
  // The forces will be recomputed from scratch (grains removed or moved rigidly, springs
  // released): anything derived from the old ones is void.
  virtual void state_reset(Particles&) {}
};

}  // namespace crater
