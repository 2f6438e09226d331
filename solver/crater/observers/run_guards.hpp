// Observers that end an impact with an error: a stop signal (SIGTERM/SIGINT, polled by all
// ranks together) and a projectile that reached the container bottom (it has no wall contacts,
// docs/engine.md "Known limits").
#pragma once

#include "crater/simulation.hpp"

namespace crater {

// Steps between polls for a stop signal (each poll is a reduction over the ranks).
constexpr std::int64_t kStopPollSteps = 100;

// Throws StopRequested when any rank was signalled; for Trigger::every_steps(kStopPollSteps).
void poll_stop_signal(const Simulation& sim);

// Throws when the projectile's bottom passed the container bottom.
void guard_bottom(const Simulation& sim);

}  // namespace crater
