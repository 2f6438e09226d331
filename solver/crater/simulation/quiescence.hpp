// Far-field quiescence (issue 6, docs/model.md): most of a bed never moves much during an
// impact, yet a plain DEM step evaluates every one of its contacts. Here an owned grain that has
// stayed slow and nearly force-balanced for quiet_steps steps falls asleep: it is held at rest,
// and its contacts with other sleeping owned grains are no longer evaluated. Their force cannot
// change while neither grain moves, so each sleeper keeps it as `frozen_force` and its net force
// stays known exactly: evaluated contacts (with awake grains, ghosts, walls) + frozen ones +
// gravity.
//
// Wake-up rule, checked every step after the forces: a sleeper wakes when
//   - its net force exceeds force_fraction × m g (a force change reached it through a contact:
//     this is what carries an impact's load through a dense bed, where grains barely move), or
//   - a grain of its neighbour list (which reaches a skin beyond contact) moves faster than the
//     wake speed (a grain is about to arrive; marked by the pair loop, which visits every pair
//     with an awake member anyway), or
//   - it is in the projectile's list.
// A woken grain takes its frozen force back at once, so its first kick uses its full force.
// What is neglected is a force imbalance below force_fraction × m g and partner motion below
// the wake speed; deploy/bench/model_error.py measures what that costs in δ, D_c, t_c, a_y.
//
// It is a plug-in of the step (step_hooks.hpp): Simulation installs it when
// SimulationSettings::quiescence is enabled and otherwise knows nothing of it.
#pragma once

#include <cstdint>
#include <vector>

#include "crater/contact/contact_parameters.hpp"
#include "crater/forces/contact_forces.hpp"
#include "crater/neighbor/neighbor_list.hpp"
#include "crater/parallel/communicator.hpp"
#include "crater/simulation/step_hooks.hpp"
#include "crater/state/particles.hpp"

namespace crater {

struct QuiescenceSettings {
  bool enabled = false;
  double speed = 0.0;             // sleep and wake speed (m/s)
  std::int32_t quiet_steps = 50;  // steps a grain must stay quiet before it sleeps
  double force_fraction = 0.1;    // sleep below, wake above this × m g of net force
};

class QuiescenceTracker final : public StepHooks {
 public:
  QuiescenceTracker(const QuiescenceSettings& settings, double gravity);

  // The step's points (step_hooks.hpp): index after a list build, the pair loop's view, wake
  // after the forces, sleep after the kick; a reset wakes every grain (no frozen shares).
  void lists_rebuilt(StepState& s) override { index(s.neighbors, s.grains.owned()); }
  // Before the pair loop (ghosts updated): flags the fast grains, ghosts included, and clears
  // the wake marks that the loop sets for sleepers with a fast list partner.
  std::optional<SleeperWake> pair_loop_view(const Particles& g) override;
  void forces_done(StepState& s) override {
    wake_disturbed(s.grains, s.neighbors, s.near_projectile, s.model.grain_grain);
  }
  void kicked(StepState& s) override;
  void state_reset(Particles& g) override { g.wake_all(); }

  // The counts behind awake_fraction, for checkpoints.
  void counts(std::int64_t& grain_steps, std::int64_t& awake) const {
    grain_steps = grain_steps_;
    awake = awake_grain_steps_;
  }
  void set_counts(std::int64_t grain_steps, std::int64_t awake) {
    grain_steps_ = grain_steps;
    awake_grain_steps_ = awake;
  }

  // Share of the owned grains' steps that were integrated (not held asleep); collective.
  double awake_fraction(const Communicator& comm) const;

  // Indexes the list after each rebuild, so that a grain's pairs are found from either side
  // (the list stores each pair once): each step then evaluates contacts only of fast or changing
  // grains, besides a few O(n) flag passes.
  void index(const NeighborList& list, std::size_t owned);

  // After the forces, before the kick: wakes disturbed sleepers (restoring their full force)
  // and holds the others at rest (no force, so the integrator leaves them in place).
  void wake_disturbed(Particles& g, NeighborList& list, const ProjectileNeighbors& near_projectile,
                      const ContactParameters& p);

  // After the kick: counts the awake grains' quiet steps and puts to sleep those that reached
  // the limit, freezing their contacts with sleepers. Returns the number of owned grains awake.
  std::size_t sleep_quiet(Particles& g, NeighborList& list,
                          const ProjectileNeighbors& near_projectile, const ContactParameters& p);

 private:
  bool fast(const Particles& g, std::size_t i) const;
  // Calls visit(i, j, k) for every owned pair (slot k of row i) that has grain c in it.
  template <class Visit>
  void for_each_owned_pair_of(std::size_t c, const NeighborList& list, Visit&& visit) const;
  // Moves the force of each owned pair with a changed member and a sleeping partner into (sign
  // +1) or out of (sign −1) the sleepers' frozen force.
  void transfer_frozen_pairs(Particles& g, NeighborList& list, const ContactParameters& p,
                             double sign) const;

  QuiescenceSettings settings_;
  double speed_sq_;
  double force_per_mass_;           // force_fraction × g
  std::vector<std::uint8_t> fast_;  // per grain, ghosts included, for the pair loop
  // Sleepers to wake (marked by the pair loop, then by wake_disturbed), or grains that fell
  // asleep in sleep_quiet; pair_loop_view clears it before each step's pair loop.
  std::vector<std::uint8_t> changed_;
  std::vector<std::size_t> changed_list_;
  // The list seen from the partner's side: slots whose partner is j are
  // incoming_slot[incoming_offset[j] .. incoming_offset[j+1]), with their rows.
  std::vector<std::size_t> incoming_offset_;
  std::vector<std::size_t> incoming_slot_;
  std::vector<std::uint32_t> incoming_row_;
  std::int64_t grain_steps_ = 0;        // Σ owned grains over this rank's steps
  std::int64_t awake_grain_steps_ = 0;  // of which awake
};

}  // namespace crater
