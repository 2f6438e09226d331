#include "crater/bed_stepper.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "crater/diagnostics/energy.hpp"
#include "crater/observers/run_guards.hpp"
#include "crater/observers/stop_estimate.hpp"
#include "crater/observers/stop_signal.hpp"
#include "crater/simulation/run_accounting.hpp"

namespace crater::bed_steps {

void BedStepper::after_step(const Simulation& sim) {
  const Communicator& comm = sim.comm();
  stop_.poll(sim);
  if (stop_.requested() ? !stop_.checkpoint_due(sim) : !sim.rebuilt_in_last_step()) return;
  const double waited = seconds_since(last_);
  if (!stop_.requested() && comm.max(waited >= checkpoints_->sink.interval ? 1.0 : 0.0) == 0.0)
    return;
  BedRunState c = st_;
  c.counters = sim.counters();
  c.bottom_height = sim.walls().bottom;
  c.settle_time = rep_.settle_time, c.settled = rep_.settled;
  c.trim_height = rep_.trim_height, c.trimmed_grains = rep_.trimmed_grains;
  c.steps = rep_.steps, c.warnings = rep_.warnings;
  c.wall_seconds = seconds_since(t0_);
  const auto gather_start = Clock::now();
  const ImpactCheckpoint checkpoint = gather_bed_checkpoint(sim, c, spec_json_);
  if (comm.is_root()) checkpoints_->sink.save(checkpoint, seconds_since(gather_start));
  last_ = Clock::now();
  if (stop_.requested()) {
    stop_after_checkpoint(comm, std::string("stopped by a signal during bed preparation (") +
                                    bed_stage_name(st_.stage) + "), checkpoint at step " +
                                    std::to_string(sim.step_count()));
  }
}

// Runs until the mean kinetic energy per grain drops below ratio × m̄ g d̄ (checked every
// millisecond of simulated time, not before min_time) or max_time passes. Returns whether it did.
// The loop's start, threshold and current block's end live in the stepper's state, so that a
// resumed loop (`resumed`) finishes the block its checkpoint was taken in, then checks as the
// uninterrupted one did.
bool run_until_calm(Simulation& sim, BedStepper& run, const std::string& phase, double min_time,
                    double max_time, double ratio, const ProgressCallback& progress, bool resumed) {
  BedRunState& st = run.state();
  if (!resumed) {
    const GrainStatistics s = grain_statistics(sim);
    st.calm_threshold =
        ratio * s.m_mean * (-sim.settings().gravity.y()) * s.d_mean * static_cast<double>(s.count);
    st.stage_start = sim.time();
  }
  const double threshold = st.calm_threshold;
  const auto check_every = std::max<std::int64_t>(1, std::llround(1e-3 / sim.time_step()));
  // The previous report's energy, for the ETA: the decay between two reports (stop_estimate.hpp).
  double reported_at = -1.0, reported_energy = 0.0;
  for (bool mid_block = resumed;; mid_block = false) {
    if (!mid_block) {
      if (!(sim.time() - st.stage_start < max_time)) return false;
      st.stage_end = sim.step_count() + check_every;
    }
    run.run_to(sim, st.stage_end);
    run.poll(sim.comm(), phase.c_str());
    const double elapsed = sim.time() - st.stage_start;
    const double ke = grain_kinetic_energy(sim.grains(), sim.comm());
    if (progress && sim.step_count() % (50 * check_every) == 0) {
      std::ostringstream m;
      m << "kinetic energy " << ke << " J (calm below " << threshold << " J)";
      const double end = reported_at < 0.0
                             ? -1.0
                             : calm_end_estimate(reported_at, reported_energy, elapsed, ke,
                                                 threshold, min_time, max_time);
      if (end > 0.0) m << ", expected calm at " << end << " s";
      progress({phase, sim.step_count(), elapsed, seconds_since(run.t0()),
                fraction_of(elapsed, end), m.str()});
      reported_at = elapsed, reported_energy = ke;
    }
    if (elapsed >= min_time && ke < threshold) return true;
  }
}

}  // namespace crater::bed_steps
