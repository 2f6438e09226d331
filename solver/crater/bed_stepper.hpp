// The steps of a bed preparation (bed_preparation.cpp): a stepper that takes the preparation's
// checkpoints as it goes, and the settle's "until calm" loop. Internal to bed preparation.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

#include "crater/bed_checkpoint.hpp"
#include "crater/bed_preparation_report.hpp"
#include "crater/observers/run_guards.hpp"
#include "crater/observers/stop_signal.hpp"
#include "crater/simulation/simulation.hpp"
#include "crater/state/progress.hpp"
#include "crater/state/scene_config.hpp"

namespace crater::bed_steps {

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The preparation's steps, and its checkpoints (bed_checkpoint.hpp) when it has a sink: after a
// step that rebuilt the lists, when the interval has passed on rank 0's clock or a stop signal
// arrived (polled every kStopPollSteps steps); after the one on a signal it throws RunStopped.
// `st` is kept current by the stages, so that a checkpoint holds where they stand.
class BedStepper {
 public:
  BedStepper(const BedCheckpoints* checkpoints, const SceneConfig& scene, BedRunState& st,
             BedPreparationReport& rep, Clock::time_point t0)
      : checkpoints_(checkpoints && checkpoints->sink.enabled() ? checkpoints : nullptr),
        spec_json_(scene.spec_json),
        st_(st),
        rep_(rep),
        t0_(t0) {
    if (checkpoints_) st_.label = checkpoints_->label;
  }

  // Steps `sim` until its step count is `end`.
  void run_to(Simulation& sim, std::int64_t end) {
    if (!checkpoints_) return sim.run(end - sim.step_count());
    while (sim.step_count() < end) {
      sim.step();
      after_step(sim);
    }
  }

  // Without checkpoints a stop signal ends the preparation between its blocks of steps, as it
  // always did; with them, run_to stops after a checkpoint.
  void poll(const Communicator& comm, const char* where) const {
    if (!checkpoints_) throw_if_stop_requested(comm, where);
  }

  BedRunState& state() { return st_; }
  BedPreparationReport& report() { return rep_; }
  Clock::time_point t0() const { return t0_; }

 private:
  void after_step(const Simulation& sim);

  const BedCheckpoints* checkpoints_;
  std::string spec_json_;
  BedRunState& st_;
  BedPreparationReport& rep_;
  Clock::time_point t0_;
  Clock::time_point last_ = Clock::now();
  StopRequest stop_;
};

// Runs until the mean kinetic energy per grain drops below ratio × m̄ g d̄ (checked every
// millisecond of simulated time, not before min_time) or max_time passes. Returns whether it did.
// The loop's start, threshold and current block's end live in the stepper's state, so that a
// resumed loop (`resumed`) finishes the block its checkpoint was taken in, then checks as the
// uninterrupted one did.
bool run_until_calm(Simulation& sim, BedStepper& run, const std::string& phase, double min_time,
                    double max_time, double ratio, const ProgressCallback& progress, bool resumed);

}  // namespace crater::bed_steps
