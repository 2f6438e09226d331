// Observers that end an impact with an error: a stop signal (SIGTERM/SIGINT, polled by all
// ranks together) and a projectile that reached the container bottom (it has no wall contacts,
// docs/engine.md "Known limits").
#pragma once

#include "crater/simulation.hpp"

namespace crater {

// Steps between polls for a stop signal (each poll is a reduction over the ranks).
constexpr std::int64_t kStopPollSteps = 100;
// Steps a stopping run waits for a list rebuild to checkpoint at (a run resumed from there goes
// on bit-identically); past them it checkpoints at once, since a bed at rest may not rebuild
// for minutes and a batch system's stop does not wait (the resume then differs by round-off).
constexpr std::int64_t kStopRebuildWaitSteps = 10 * kStopPollSteps;

// Whether a stopping run checkpoints after this step: at a rebuild, or when it waited too long.
inline bool checkpoint_to_stop(const Simulation& sim, std::int64_t stop_step) {
  return sim.rebuilt_in_last_step() || sim.step_count() - stop_step >= kStopRebuildWaitSteps;
}

// Throws StopRequested when any rank was signalled; for Trigger::every_steps(kStopPollSteps).
void poll_stop_signal(const Simulation& sim);

// Throws when the projectile's bottom passed the container bottom.
void guard_bottom(const Simulation& sim);

}  // namespace crater
