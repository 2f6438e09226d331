// Observers that end an impact with an error: a stop signal (SIGTERM, SIGINT, SIGUSR1, polled by
// all ranks together) and a projectile that reached the container bottom (it has no wall contacts,
// docs/engine.md "Known limits").
#pragma once

#include "crater/observers/stop_signal.hpp"
#include "crater/simulation/simulation.hpp"

namespace crater {

// Steps between polls for a stop signal (each poll is a reduction over the ranks).
constexpr std::int64_t kStopPollSteps = 100;
// A stop signal as a checkpointing run sees it: polled by all ranks together every
// kStopPollSteps; once requested, the run checkpoints at the next list rebuild (a run resumed
// from there goes on bit-identically) or after kWaitSteps without one, since a bed at rest may
// not rebuild for minutes and a batch system's stop does not wait (that resume differs by
// round-off).
class StopRequest {
 public:
  static constexpr std::int64_t kWaitSteps = 10 * kStopPollSteps;

  void poll(const Simulation& sim) {
    if (requested_ || sim.step_count() % kStopPollSteps != 0) return;
    requested_ = stop_requested(sim.comm());
    step_ = sim.step_count();
  }
  bool requested() const { return requested_; }
  // Whether the stop's checkpoint is due after this step.
  bool checkpoint_due(const Simulation& sim) const {
    return requested_ && (sim.rebuilt_in_last_step() || sim.step_count() - step_ >= kWaitSteps);
  }

 private:
  bool requested_ = false;
  std::int64_t step_ = 0;  // the step the stop was seen at
};

// Throws StopRequested when any rank was signalled; for Trigger::every_steps(kStopPollSteps).
void poll_stop_signal(const Simulation& sim);

// Throws when the projectile's bottom passed the container bottom.
void guard_bottom(const Simulation& sim);

}  // namespace crater
