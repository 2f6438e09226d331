// Progress of a running impact, every outputs.progress_interval: the projectile samples gathered
// since the last report and a progress line (depth, V_y, and on several ranks the grains per
// rank), with the fraction done of the time to the stop rule's estimated end (stop_estimate.hpp).
#pragma once

#include <chrono>
#include <cstddef>
#include <functional>

#include "crater/diagnostics/projectile_probe.hpp"
#include "crater/observers/stop_criterion.hpp"
#include "crater/simulation/simulation.hpp"
#include "crater/state/progress.hpp"
#include "crater/state/run_result.hpp"

namespace crater {

class ProgressReporter {
 public:
  using KinematicsCallback = std::function<void(const KinematicsSeries& series, std::size_t first)>;
  ProgressReporter(ProgressCallback progress, KinematicsCallback kinematics,
                   const ProjectileProbe& probe, const StopRule& rule, double impact_speed,
                   const StopCriterion& stop, std::chrono::steady_clock::time_point start)
      : progress_(std::move(progress)),
        kinematics_(std::move(kinematics)),
        probe_(probe),
        rule_(rule),
        impact_speed_(impact_speed),
        stop_(stop),
        start_(start) {}
  void operator()(const Simulation& sim);  // collective on several ranks
  // The samples not reported yet, from the whole series `final`.
  void finish(const KinematicsSeries& final) const;
  // Samples reported so far (a checkpoint's state).
  std::size_t reported_samples() const { return reported_samples_; }
  void set_reported_samples(std::size_t n) { reported_samples_ = n; }

 private:
  ProgressCallback progress_;
  KinematicsCallback kinematics_;
  const ProjectileProbe& probe_;
  StopRule rule_;
  double impact_speed_;
  const StopCriterion& stop_;
  std::chrono::steady_clock::time_point start_;
  std::size_t reported_samples_ = 0;
};

}  // namespace crater
