// The state of one DEM system (grains, walls, optional projectile) and its time step.
// Diagnostics observe it between steps; they never run inside the force loop.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "crater/container_walls.hpp"
#include "crater/forces/contact_forces.hpp"
#include "crater/forces/contact_model.hpp"
#include "crater/neighbor/neighbor_list.hpp"
#include "crater/particles.hpp"
#include "crater/projectile.hpp"

namespace crater {

// Thrown when the state stops being physical (NaN, huge overlaps, energy growth).
class NumericalInstability : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SimulationSettings {
  double time_step = 1e-6;
  Vec3 gravity = Vec3(0.0, -9.81, 0.0);
  double skin = 1e-4;
  PairSearch search = PairSearch::kCellList;
  int sort_every_rebuilds = 20;      // spatial re-sort of the grains (0: never)
  bool rebuild_every_step = false;   // for tests: lists rebuilt each step (same physics)
  double max_overlap_fraction = 0.2; // blow-up when an overlap exceeds this × smaller radius
  int health_check_interval = 200;   // steps between NaN and energy checks
  double energy_growth_tolerance = 0.05;  // relative growth of mechanical energy that is a blow-up
};

struct EnergyBreakdown {
  double kinetic = 0.0;    // translational + rotational, grains and projectile
  double potential = 0.0;  // gravity, from the container bottom
  double elastic = 0.0;    // normal Hertz springs
  double total() const { return kinetic + potential + elastic; }
};

class Simulation {
 public:
  Simulation(Particles grains, ContainerWalls walls, ContactModel model, SimulationSettings settings);

  // One time step; the phases in order:
  //   1. half kick + drift      (v(t+dt/2), x(t+dt))
  //   2. neighbour lists        (rebuilt when a grain may have moved half a skin)
  //   3. forces                 (contacts with grains, walls, projectile; gravity)
  //   4. half kick              (v(t+dt))
  //   5. numerical health       (overlaps every step; NaN and energy every few steps)
  void step();
  void run(std::int64_t steps);

  Particles& grains() { return grains_; }
  const Particles& grains() const { return grains_; }
  ProjectileState& projectile() { return projectile_; }
  const ProjectileState& projectile() const { return projectile_; }
  const ContainerWalls& walls() const { return walls_; }
  ContactModel& model() { return model_; }
  const ContactModel& model() const { return model_; }
  const SimulationSettings& settings() const { return settings_; }
  const NeighborList& neighbors() const { return neighbors_; }
  const ContactStatistics& last_contacts() const { return stats_; }
  std::int64_t list_rebuilds() const { return list_rebuilds_; }

  double time() const { return time_; }
  std::int64_t step_count() const { return step_count_; }
  double time_step() const { return settings_.time_step; }

  // Places the projectile; forces and the energy reference are recomputed.
  void set_projectile(const ProjectileState& p);
  // Removes the grains whose flag is false, keeping the others' contact histories.
  void keep_grains(const std::vector<bool>& keep);
  // Moves everything by a rigid vertical offset (to put the bed surface at y = 0).
  void shift_vertically(double dy);
  // Sets the grain velocities and spins to zero (used after settling).
  void freeze_grains();

  double grain_kinetic_energy() const;
  // Bytes held by the grain arrays and the neighbour lists (the engine's own footprint).
  std::size_t memory_bytes() const;
  EnergyBreakdown energy() const;
  std::vector<PairContactRecord> active_contacts() const { return neighbors_.active_contacts(grains_); }
  void restore_contacts(const std::vector<PairContactRecord>& records);
  // Continues a saved state exactly: its histories are restored and its stored forces (those
  // of its last step) start the next half kick, as if the run had never stopped.
  void resume(const std::vector<PairContactRecord>& records);
  // Releases every spring (pairs, walls, projectile); tests use it to show history matters.
  void clear_contact_histories();

  // Forces the next step to rebuild lists and recompute forces first (after outside edits).
  void invalidate() { ready_ = false; }

 private:
  void prepare();
  bool lists_are_stale(double grain_move) const;
  bool projectile_list_is_stale(double grain_move) const;
  void rebuild_lists();
  double projectile_skin() const;
  void compute_forces(double history_dt);
  void check_overlaps() const;
  void check_health();

  Particles grains_;
  ContainerWalls walls_;
  ContactModel model_;
  SimulationSettings settings_;
  NeighborList neighbors_;
  ProjectileNeighbors projectile_neighbors_;
  WallNeighbors wall_neighbors_;
  ProjectileState projectile_;
  ContactStatistics stats_;
  double time_ = 0.0;
  std::int64_t step_count_ = 0;
  std::int64_t rebuilds_since_sort_ = 0;
  std::int64_t list_rebuilds_ = 0;
  bool ready_ = false;           // lists built for the current state
  bool forces_current_ = false;  // grain forces belong to the current state
  double energy_reference_ = 0.0;
};

}  // namespace crater
