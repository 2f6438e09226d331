#include "crater/simulation/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <optional>
#include <sstream>

#include "crater/diagnostics/energy.hpp"
#include "crater/simulation/velocity_verlet.hpp"

namespace crater {

Simulation::Simulation(Particles grains, ContainerWalls walls, ContactModel model,
                       SimulationSettings settings, const Communicator& comm,
                       DomainDecomposition domain)
    : comm_(comm),
      exchange_(comm, std::move(domain)),
      grains_(std::move(grains)),
      walls_(walls),
      model_(model),
      settings_(settings),
      neighbors_(settings.skin, settings.search) {
  if (settings.quiescence.enabled) {
    add_hooks(std::make_unique<QuiescenceTracker>(settings.quiescence, -settings.gravity.y()));
  }
}

namespace {

// Adds the seconds of its scope to a counter.
class PhaseTimer {
 public:
  explicit PhaseTimer(double& total) : total_(total), start_(std::chrono::steady_clock::now()) {}
  ~PhaseTimer() {
    total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  PhaseTimer(const PhaseTimer&) = delete;
  PhaseTimer& operator=(const PhaseTimer&) = delete;

 private:
  double& total_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace

void Simulation::step() {
  if (!ready_) prepare();
  const double dt = settings_.time_step;
  MotionGauge gauge = neighbors_.motion_gauge(grains_.owned());
  {
    PhaseTimer t(times_.integrate);
    kick_drift_and_restart_forces(grains_, dt, settings_.gravity, gauge);
    kick_and_drift(projectile_, settings_.gravity, dt);
  }
  const ListMotion motion = gauge.motion();
  double moved[2] = {motion.max_move, motion.skin_used_up ? 1.0 : 0.0};
  {
    PhaseTimer t(times_.reductions);
    comm_.max(moved, 2);
  }
  const double grain_move = moved[0];
  rebuilt_in_last_step_ = lists_are_stale(moved[1] > 0.0);
  if (rebuilt_in_last_step_) {
    PhaseTimer t(times_.lists);
    rebuild_lists();
  } else {
    PhaseTimer t(times_.ghosts);
    exchange_.update_ghosts(grains_);
    if (projectile_.active && projectile_neighbors_.is_stale(projectile_, grain_move)) {
      projectile_neighbors_.rebuild(grains_, projectile_, projectile_skin(), grain_move);
    }
  }
  // A rebuild may have moved grains between rows and ranks: their forces start again.
  compute_forces(dt, rebuilt_in_last_step_ ? ForceStart::kRestart : ForceStart::kRestarted);
  {
    PhaseTimer t(times_.integrate);
    StepState state = hook_state();
    for (auto& h : hooks_) h->forces_done(state);
    kick(grains_, dt);
    kick(projectile_, settings_.gravity, dt);
    for (auto& h : hooks_) h->kicked(state);
  }
  time_ += dt;
  ++step_count_;
  {
    PhaseTimer t(times_.reductions);
    check_overlaps();
  }
  if (step_count_ % settings_.health_check_interval == 0) check_health();
}

void Simulation::run(std::int64_t steps) {
  for (std::int64_t s = 0; s < steps; ++s) step();
}

// Velocity Verlet's set-up: lists, and the forces at the current state for the first half kick.
// The springs are evaluated without advancing their histories, which already belong to the
// state. A resumed state keeps its stored forces instead (they were computed with the half-step
// velocities, which are gone), so it continues exactly.
void Simulation::prepare() {
  if (resumed_energy_reference_) {
    // A checkpoint's state: built as it was at its step's rebuild (resume_at_rebuild).
    std::vector<PairContactRecord> records = std::move(handed_over_);
    handed_over_.clear();
    grains_.drop_ghosts();
    exchange_.migrate(grains_, records);  // on another rank count grains may change owner
    build_lists_after_migration(&records, HotFlags::kKeep);  // the checkpoint's skins
  } else {
    rebuild_lists();
  }
  if (!forces_current_) {
    compute_forces(0.0, ForceStart::kRestart);
  } else if (projectile_forces_pending_ && projectile_.active) {
    add_starting_projectile_forces();
  }
  projectile_forces_pending_ = false;
  forces_current_ = true;
  energy_reference_ =
      resumed_energy_reference_.value_or(mechanical_energy(mechanical_system()).total());
  resumed_energy_reference_.reset();
  ready_ = true;
}

// A pair the list lacks can touch only after a grain moved more than half its skin.
bool Simulation::lists_are_stale(bool some_grain_used_its_skin) const {
  return settings_.rebuild_every_step || some_grain_used_its_skin;
}

// The projectile's own list has a thicker skin (it is cheap: a few hundred grains), so that a
// fast projectile does not force rebuilds of the whole grain list.
double Simulation::projectile_skin() const {
  return std::max(settings_.skin, 0.25 * projectile_.radius);
}

// Lists are rebuilt together with the parallel layout: grains that left this rank's domain
// migrate (carrying their histories), owned grains are re-sorted now and then, ghosts are
// rebuilt, and the pair list takes the histories over.
//
// Histories handed over (a resumed or trimmed state) go in as records, with every contact the
// list holds. Otherwise the list carries its own histories over by the grains' ids
// (NeighborList::rebuild_carrying), and records are made only for the contacts of grains that
// leave this rank, against the cuts they leave by: at 10⁶ grains on 2 ranks a record per
// contact at every build (≈ 1.5 × 10⁶ per rank, all hashed) had made list builds the step's
// largest cost while a bed settles (docs/performance.md, "A paper-scale bed").
void Simulation::rebuild_lists() {
  ++list_rebuilds_;
  const bool sort_now = settings_.sort_every_rebuilds > 0 &&
                        rebuilds_since_sort_++ % settings_.sort_every_rebuilds == 0;
  std::vector<PairContactRecord> records = std::move(handed_over_);
  handed_over_.clear();
  const bool handed = !records.empty();
  if (handed) {
    const auto current = neighbors_.active_contacts(grains_);
    records.insert(records.end(), current.begin(), current.end());
  }
  grains_.drop_ghosts();
  if (comm_.size() > 1) {
    exchange_.rebalance_if_due(grains_, neighbors_);
    if (!handed) records = neighbors_.active_contacts_of(grains_, leaving_grains());
  }
  exchange_.migrate(grains_, records);
  if (sort_now) sort_owned_grains();
  if (handed) {
    build_lists_after_migration(&records);
  } else {
    build_lists_carrying(records);
  }
}

// One flag per owned grain: outside this rank's domain (it migrates at the next exchange).
std::vector<std::uint8_t> Simulation::leaving_grains() const {
  std::vector<std::uint8_t> leaving(grains_.owned());
  for (std::size_t i = 0; i < leaving.size(); ++i) {
    leaving[i] = !exchange_.domain().owns(grains_.position[i]);
  }
  return leaving;
}

// The owned grains' skins (chosen now, or kept as a checkpoint stored them), ghosts (which bring
// their owners' skins), the pair list (histories handed over as records, or carried row by row),
// the projectile's and the walls' lists, then the plug-ins.
void Simulation::build_lists_after_migration(std::vector<PairContactRecord>* records,
                                             HotFlags hot) {
  build_skins_and_ghosts(hot);
  neighbors_.rebuild(grains_, records);
  build_other_lists();
}

void Simulation::build_lists_carrying(const std::vector<PairContactRecord>& arrived) {
  build_skins_and_ghosts(HotFlags::kChoose);
  neighbors_.rebuild_carrying(grains_, arrived);
  build_other_lists();
}

// The owned grains' skins first, so that the ghosts carry them, then the list's skins.
void Simulation::build_skins_and_ghosts(HotFlags hot) {
  if (hot == HotFlags::kChoose) choose_hot_grains();
  exchange_.build_ghosts(grains_, ghost_cutoff());
  apply_hot_grains();
}

// The projectile's and the walls' lists, then the plug-ins (after the pair list).
void Simulation::build_other_lists() {
  projectile_neighbors_.rebuild(grains_, projectile_, projectile_skin(), 0.0);
  wall_neighbors_.rebuild(grains_, walls_, neighbors_);
  StepState state = hook_state();
  for (auto& h : hooks_) h->lists_rebuilt(state);
}

// Spatial order keeps neighbours close in memory (spatial_order.hpp).
void Simulation::sort_owned_grains() {
  if (grains_.size() < 2) return;
  double r_max = 0.0;
  for (double r : grains_.radius) r_max = std::max(r_max, r);
  grains_.permute(spatial_order(grains_.position, grains_.size(), 2.0 * r_max + settings_.skin,
                                settings_.spatial_order));
}

// Ghosts are needed out to the longest pair reach, 2 r_max + the widest skin, over all ranks'
// grains.
double Simulation::ghost_cutoff() const {
  double r_max = 0.0;
  for (std::size_t i = 0; i < grains_.owned(); ++i) r_max = std::max(r_max, grains_.radius[i]);
  return 2.0 * comm_.max(r_max) + (hot_skins_on() ? hot_skin() : settings_.skin);
}

void Simulation::compute_forces(double history_dt, ForceStart start) {
  {
    PhaseTimer timer(times_.forces);
    if (start == ForceStart::kRestart) {
      for (std::size_t i = 0; i < grains_.owned(); ++i)
        restart_force(grains_, i, settings_.gravity);
    }
    stats_ = ContactStatistics{};
    std::optional<SleeperWake> sleepers;
    for (auto& h : hooks_) {
      if (auto view = h->pair_loop_view(grains_)) sleepers.emplace(*view);
    }
    add_grain_grain_forces(grains_, neighbors_, model_.grain_grain, history_dt, stats_,
                           sleepers ? &*sleepers : nullptr);
    add_wall_forces(grains_, walls_, wall_neighbors_, model_.grain_wall, history_dt, stats_);
    add_projectile_forces(grains_, projectile_, projectile_neighbors_, model_.grain_projectile,
                          history_dt, stats_);
  }
  reduce_projectile_forces();
}

// A projectile placed on a resumed bed: its contact forces at the current state join the stored
// forces for its first half kick. It is placed touching the bed, where a vanishing overlap's
// Hertz damping is not small (3e-3 of its weight in a LIGGGHTS bench case at 1.4 m/s).
void Simulation::add_starting_projectile_forces() {
  add_projectile_forces(grains_, projectile_, projectile_neighbors_, model_.grain_projectile, 0.0,
                        stats_);
  reduce_projectile_forces();
}

void Simulation::reduce_projectile_forces() {
  if (projectile_.active && comm_.size() > 1) {
    // One small all-reduce: every rank then advances the same projectile.
    PhaseTimer timer(times_.reductions);
    double ft[6] = {projectile_.contact_force.x(),  projectile_.contact_force.y(),
                    projectile_.contact_force.z(),  projectile_.contact_torque.x(),
                    projectile_.contact_torque.y(), projectile_.contact_torque.z()};
    comm_.sum(ft, 6);
    projectile_.contact_force = Vec3(ft[0], ft[1], ft[2]);
    projectile_.contact_torque = Vec3(ft[3], ft[4], ft[5]);
  }
}

void Simulation::check_overlaps() {
  const double worst = comm_.max(stats_.max_overlap_ratio);
  largest_overlap_ratio_ = std::max(largest_overlap_ratio_, worst);
  if (worst <= settings_.max_overlap_fraction) return;
  std::ostringstream msg;
  msg << "numerical blow-up at step " << step_count_ << " (t = " << time_
      << " s): a contact overlap reached " << 100.0 * worst << " % of a grain radius (limit "
      << 100.0 * settings_.max_overlap_fraction << " %); the time step " << settings_.time_step
      << " s is too large for this stiffness and speed";
  throw NumericalInstability(msg.str());
}

void Simulation::check_health() {
  auto finite = [](const Vec3& v) { return v.allFinite(); };
  const bool grains_finite =
      std::all_of(grains_.position.begin(), grains_.position.end(), finite) &&
      std::all_of(grains_.velocity.begin(), grains_.velocity.end(), finite);
  const bool projectile_finite = finite(projectile_.position) && finite(projectile_.velocity);
  const std::int64_t broken = comm_.sum(std::int64_t{grains_finite && projectile_finite ? 0 : 1});
  if (broken > 0) {
    std::ostringstream msg;
    msg << "numerical blow-up at step " << step_count_ << " (t = " << time_
        << " s): non-finite positions or velocities";
    throw NumericalInstability(msg.str());
  }
  // Contacts only dissipate and the walls do no work: mechanical energy cannot grow.
  const double e = mechanical_energy(mechanical_system()).total();
  if (e > energy_reference_ * (1.0 + settings_.energy_growth_tolerance)) {
    std::ostringstream msg;
    msg << "numerical blow-up at step " << step_count_ << " (t = " << time_
        << " s): mechanical energy grew from " << energy_reference_ << " J to " << e
        << " J; reduce the time step";
    throw NumericalInstability(msg.str());
  }
}

void Simulation::set_projectile(const ProjectileState& p, ProjectileContacts contacts) {
  projectile_ = p;
  projectile_forces_pending_ = contacts == ProjectileContacts::kNew;
  ready_ = false;
}

void Simulation::resume(const std::vector<PairContactRecord>& records) {
  handed_over_ = records;
  forces_current_ = true;
  ready_ = false;
}

SimulationCounters Simulation::counters() const {
  SimulationCounters c;
  c.time = time_;
  c.step_count = step_count_;
  c.rebuilds_since_sort = rebuilds_since_sort_;
  c.list_rebuilds = list_rebuilds_;
  c.energy_reference = energy_reference_;
  c.largest_overlap_ratio = largest_overlap_ratio_;
  c.migrations = exchange_.migrations();
  c.x_cuts = exchange_.domain().interior_cuts(0);
  c.z_cuts = exchange_.domain().interior_cuts(2);
  if (const auto* q = hooks_of<QuiescenceTracker>()) q->counts(c.grain_steps, c.awake_grain_steps);
  return c;
}

void Simulation::resume_at_rebuild(const std::vector<PairContactRecord>& records,
                                   const SimulationCounters& c, bool same_ranks) {
  resume(records);
  time_ = c.time;
  step_count_ = c.step_count;
  rebuilds_since_sort_ = c.rebuilds_since_sort;
  list_rebuilds_ = c.list_rebuilds;
  largest_overlap_ratio_ = c.largest_overlap_ratio;
  resumed_energy_reference_ = c.energy_reference;
  if (same_ranks) exchange_.restore(c.x_cuts, c.z_cuts, c.migrations);
  if (auto* q = hooks_of<QuiescenceTracker>()) q->set_counts(c.grain_steps, c.awake_grain_steps);
}

void Simulation::keep_grains(const std::vector<bool>& keep) {
  handed_over_ = neighbors_.active_contacts(grains_);
  grains_.drop_ghosts();
  grains_.keep_if(keep);
  reset_hooks();
  neighbors_ = NeighborList(settings_.skin, settings_.search);
  ready_ = false;
  forces_current_ = false;
}

void Simulation::shift_vertically(double dy) {
  for (auto& x : grains_.position) x.y() += dy;
  reset_hooks();
  walls_.bottom += dy;
  if (walls_.lid) *walls_.lid += dy;
  if (projectile_.active) projectile_.position.y() += dy;
  ready_ = false;
  forces_current_ = false;
  // Positions moved rigidly: a rebuild is forced by prepare(), histories are kept by id.
}

void Simulation::reset_hooks() {
  for (auto& h : hooks_) h->state_reset(grains_);
}

void Simulation::clear_contact_histories() {
  reset_hooks();  // e.g. quiescence's frozen shares belonged to the released springs
  neighbors_.end_all_contacts();
  for (std::size_t i = 0; i < grains_.size(); ++i) {
    grains_.bottom_history[i].reset();
    grains_.side_history[i].reset();
    grains_.projectile_history[i].reset();
  }
}

}  // namespace crater
