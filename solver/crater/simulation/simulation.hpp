// The state of one DEM system (grains, walls, optional projectile) and its time step.
// Diagnostics observe it between steps (diagnostics/, observers/); they never run inside the
// force loop. Plug-ins (step_hooks.hpp) take part in each step at fixed points.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "crater/diagnostics/energy.hpp"
#include "crater/forces/contact_forces.hpp"
#include "crater/forces/contact_model.hpp"
#include "crater/neighbor/neighbor_list.hpp"
#include "crater/neighbor/spatial_order.hpp"
#include "crater/parallel/communicator.hpp"
#include "crater/parallel/domain_exchange.hpp"
#include "crater/simulation/quiescence.hpp"
#include "crater/simulation/step_hooks.hpp"
#include "crater/state/container_walls.hpp"
#include "crater/state/particles.hpp"
#include "crater/state/projectile.hpp"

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
  int sort_every_rebuilds = 20;                          // spatial re-sort of the grains (0: never)
  SpatialOrder spatial_order = SpatialOrder::kCellRows;  // the re-sort's order (spatial_order.hpp)
  bool rebuild_every_step = false;        // for tests: lists rebuilt each step (same physics)
  double max_overlap_fraction = 0.4;      // blow-up when an overlap exceeds this × smaller radius
  int health_check_interval = 200;        // steps between NaN and energy checks
  double energy_growth_tolerance = 0.05;  // relative growth of mechanical energy that is a blow-up
  QuiescenceSettings quiescence;          // far-field sleeping (off by default; a step plug-in)
  // During an impact, the grains near the projectile or fast get a skin this many times thicker
  // (neighbor/hot_grains.hpp), so that they do not rebuild the whole list every few steps.
  // 1: one skin for all. At most 1 + 2 r_max / skin (the cells' reach).
  double hot_skin_factor = 1.0;
};

// Wall seconds this rank spent in each phase of its steps (for load balance and scaling models;
// a reduction's time includes waiting for the slowest rank).
struct StepTimes {
  double integrate = 0.0;   // kicks and drift
  double lists = 0.0;       // list rebuilds, with migration and ghost rebuilds
  double ghosts = 0.0;      // ghost refreshes between rebuilds
  double forces = 0.0;      // contact and gravity forces of the owned grains
  double reductions = 0.0;  // all-reduces (displacement, projectile force, overlap)
  double total() const { return integrate + lists + ghosts + forces + reductions; }
};

// What a run holds beyond its grains, histories and projectile, to go on from a checkpoint
// exactly (checkpoint.hpp). The same on every rank except the quiescence counts.
struct SimulationCounters {
  double time = 0.0;
  std::int64_t step_count = 0;
  std::int64_t rebuilds_since_sort = 0;
  std::int64_t list_rebuilds = 0;
  double energy_reference = 0.0;
  double largest_overlap_ratio = 0.0;
  std::int64_t migrations = 0;         // of the domain exchange (its rebalancing period)
  std::vector<double> x_cuts, z_cuts;  // interior cuts of the (rebalanced) decomposition
  std::int64_t grain_steps = 0;        // quiescence: owned grain-steps of this rank
  std::int64_t awake_grain_steps = 0;  // of which awake
};

// One rank's part of the system: the grains it owns (plus ghosts of its neighbours'), the
// walls, and the same projectile as every other rank. With the default serial communicator
// and decomposition it is the whole system. Energy, grain sizes, memory and the awake share
// are measured from outside (diagnostics/energy.hpp, run_accounting.hpp).
class Simulation {
 public:
  // Installs the plug-ins the settings ask for (quiescence).
  Simulation(Particles grains, ContainerWalls walls, ContactModel model,
             SimulationSettings settings, const Communicator& comm = serial_communicator(),
             DomainDecomposition domain = {});

  // One time step; the phases in order, with the plug-ins' hooks (step_hooks.hpp) in brackets:
  //   1. half kick + drift      (v(t+dt/2), x(t+dt))
  //   2. neighbour lists        (rebuilt when a grain may have moved half a skin, with
  //                              migration between ranks; else ghosts refreshed)
  //                             [lists_rebuilt, after a rebuild]
  //   3. forces                 (contacts with grains, walls, projectile; gravity;
  //                              the projectile's force summed over ranks)
  //                             [pair_loop_view, before the pair loop; forces_done]
  //   4. half kick              (v(t+dt))  [kicked]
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
  const ContactStatistics& last_contacts() const { return stats_; }
  const Communicator& comm() const { return comm_; }
  // The parts the mechanical energy is computed from (diagnostics/energy.hpp).
  MechanicalSystem mechanical_system() const {
    return {grains_, projectile_, walls_, neighbors_, model_, -settings_.gravity.y(), comm()};
  }
  std::int64_t list_rebuilds() const { return list_rebuilds_; }
  // Whether the last step rebuilt the lists (after its drift): a checkpoint may follow it.
  bool rebuilt_in_last_step() const { return rebuilt_in_last_step_; }
  const StepTimes& step_times() const { return times_; }
  // Largest δ_n / (smaller radius) seen on any rank since the simulation started.
  double largest_overlap_ratio() const { return largest_overlap_ratio_; }
  const NeighborList& neighbors() const { return neighbors_; }
  const ProjectileNeighbors& projectile_neighbors() const { return projectile_neighbors_; }
  const WallNeighbors& wall_neighbors() const { return wall_neighbors_; }

  // Adds a plug-in; its hooks run after those added before it. Install the same on every rank.
  void add_hooks(std::unique_ptr<StepHooks> hooks) { hooks_.push_back(std::move(hooks)); }
  // The installed plug-in of type H, or null.
  template <class H>
  H* hooks_of() {
    for (const auto& h : hooks_) {
      if (auto* found = dynamic_cast<H*>(h.get())) return found;
    }
    return nullptr;
  }
  template <class H>
  const H* hooks_of() const {
    for (const auto& h : hooks_) {
      if (const auto* found = dynamic_cast<const H*>(h.get())) return found;
    }
    return nullptr;
  }

  double time() const { return time_; }
  std::int64_t step_count() const { return step_count_; }
  double time_step() const { return settings_.time_step; }

  // Whether a projectile's contact forces at the current state are among the stored forces a
  // resumed state starts its first half kick with.
  enum class ProjectileContacts { kNew, kInState };
  // Places the projectile; forces and the energy reference are recomputed. A new projectile
  // placed on a resumed bed (kNew) adds its contact forces at the current state to the stored
  // ones before the first half kick; a checkpoint's projectile (kInState) has them there.
  void set_projectile(const ProjectileState& p,
                      ProjectileContacts contacts = ProjectileContacts::kNew);
  // Removes the owned grains whose flag is false (flags for owned grains only), keeping the
  // others' contact histories.
  void keep_grains(const std::vector<bool>& keep);
  // Moves everything by a rigid vertical offset (to put the bed surface at y = 0).
  void shift_vertically(double dy);
  // This rank's touching pairs (owned–owned and owned–ghost), keyed by global ids.
  std::vector<PairContactRecord> active_contacts() const {
    return neighbors_.active_contacts(grains_);
  }
  // Continues a saved state exactly: its histories (records of this rank's grains, by ids) are
  // restored at the next list build and its stored forces (those of its last step) start the
  // next half kick, as if the run had never stopped.
  void resume(const std::vector<PairContactRecord>& records);
  // The counters of a checkpoint; valid right after a step that rebuilt the lists.
  SimulationCounters counters() const;
  // Continues a checkpoint taken right after a step that rebuilt the lists: the histories are
  // restored as resume() does and the next step starts with a list build from the same
  // positions that neither counts, sorts nor rebalances, so the grains' order, ghosts and
  // lists are those the uninterrupted run had, and so is every bit that follows (on the same
  // rank count; `same_ranks` false keeps the fresh decomposition's cuts).
  void resume_at_rebuild(const std::vector<PairContactRecord>& records,
                         const SimulationCounters& counters, bool same_ranks);
  // Releases every spring (pairs, walls, projectile); tests use it to show history matters.
  void clear_contact_histories();

 private:
  void prepare();
  bool lists_are_stale(bool some_grain_used_its_skin) const;
  double hot_skin() const;  // the thick skin: hot_skin_factor × skin
  bool hot_skins_on() const;
  void choose_hot_grains();
  void apply_hot_grains();
  // At a list build the hot grains are chosen again, except at a checkpoint's resume, which
  // keeps the stored choice.
  enum class HotFlags { kChoose, kKeep };
  void rebuild_lists();
  std::vector<std::uint8_t> leaving_grains() const;
  void build_lists_carrying(const std::vector<PairContactRecord>& arrived);
  void build_other_lists();
  void build_lists_after_migration(std::vector<PairContactRecord>* records,
                                   HotFlags hot = HotFlags::kChoose);
  void build_skins_and_ghosts(HotFlags hot);
  double projectile_skin() const;
  // kRestarted: the first half kick already set every owned grain's force to its weight
  // (kick_drift_and_restart_forces) and nothing has moved grains between rows since.
  enum class ForceStart { kRestart, kRestarted };
  void compute_forces(double history_dt, ForceStart start);
  void add_starting_projectile_forces();
  void reduce_projectile_forces();
  void check_overlaps();
  void sort_owned_grains();
  double ghost_cutoff() const;
  void check_health();
  StepState hook_state() { return {grains_, neighbors_, projectile_neighbors_, model_}; }
  void reset_hooks();  // forces are to be recomputed from scratch

  const Communicator& comm_;
  DomainExchange exchange_;
  Particles grains_;
  ContainerWalls walls_;
  ContactModel model_;
  SimulationSettings settings_;
  NeighborList neighbors_;
  ProjectileNeighbors projectile_neighbors_;
  WallNeighbors wall_neighbors_;
  std::vector<std::unique_ptr<StepHooks>> hooks_;
  ProjectileState projectile_;
  ContactStatistics stats_;
  double time_ = 0.0;
  std::int64_t step_count_ = 0;
  std::int64_t rebuilds_since_sort_ = 0;
  std::int64_t list_rebuilds_ = 0;
  bool ready_ = false;  // lists built for the current state
  bool rebuilt_in_last_step_ = false;
  bool forces_current_ = false;             // grain forces belong to the current state
  bool projectile_forces_pending_ = false;  // a new projectile's, not yet in the stored forces
  double energy_reference_ = 0.0;
  double largest_overlap_ratio_ = 0.0;
  StepTimes times_;
  std::vector<PairContactRecord> handed_over_;      // histories waiting for the next list build
  std::optional<double> resumed_energy_reference_;  // a checkpoint's, set by prepare()
};

}  // namespace crater
