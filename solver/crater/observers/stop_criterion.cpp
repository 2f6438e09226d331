#include "crater/observers/stop_criterion.hpp"

#include "crater/diagnostics/energy.hpp"

namespace crater {

std::string stop_reason_text(StopReason reason) {
  switch (reason) {
    case StopReason::kTimeLimit:
      return "time limit (stop.max_time)";
    case StopReason::kAtRest:
      return "projectile at rest and bed calm";
    case StopReason::kRunning:
      break;
  }
  return "";
}

void StopCriterion::operator()(const Simulation& sim) {
  const double t = sim.time();
  if (t >= rule_.max_time) {
    reason_ = StopReason::kTimeLimit;
    return;
  }
  if (sim.projectile().velocity.norm() >= rule_.rest_speed) {
    below_since_ = -1.0;
    return;
  }
  if (below_since_ < 0.0) below_since_ = t;
  if (t - below_since_ < rule_.rest_duration) return;
  if (grain_kinetic_energy(sim.grains(), sim.comm()) > rule_.bed_energy_limit) return;
  reason_ = StopReason::kAtRest;
}

}  // namespace crater
