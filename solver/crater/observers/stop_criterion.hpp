// When an impact ends (docs/engine.md, "Impact"): the projectile speed has stayed below
// stop.rest_speed for stop.rest_duration and the bed's kinetic energy is below
// stop.bed_energy_ratio × K_v, or stop.max_time has passed.
#pragma once

#include <string>

#include "crater/simulation/simulation.hpp"

namespace crater {

enum class StopReason {
  kRunning,    // not yet
  kTimeLimit,  // stop.max_time
  kAtRest,     // projectile at rest and bed calm
};

// The text a summary records for each reason.
std::string stop_reason_text(StopReason reason);

struct StopRule {
  double rest_speed = 0.0;        // m/s
  double rest_duration = 0.0;     // s
  double bed_energy_limit = 0.0;  // J
  double max_time = 0.0;          // s
};

// An observer for every step; collective (the bed's energy is summed over the ranks, which all
// hold the same projectile and so ask at the same steps).
class StopCriterion {
 public:
  explicit StopCriterion(const StopRule& rule) : rule_(rule) {}
  void operator()(const Simulation& sim);
  StopReason reason() const { return reason_; }
  bool reached() const { return reason_ != StopReason::kRunning; }
  // When the projectile fell below the rest speed (−1: it is not below); a checkpoint's state.
  double below_since() const { return below_since_; }
  void set_below_since(double t) { below_since_ = t; }

 private:
  StopRule rule_;
  double below_since_ = -1.0;  // when the projectile last fell below the rest speed
  StopReason reason_ = StopReason::kRunning;
};

}  // namespace crater
