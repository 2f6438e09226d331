#include "crater/observers/progress_reporter.hpp"

#include <sstream>

#include "crater/observers/stop_estimate.hpp"

namespace crater {

void ProgressReporter::operator()(const Simulation& sim) {
  if (kinematics_) {
    kinematics_(probe_.samples(), reported_samples_);
    reported_samples_ = probe_.samples().time.size();
  }
  if (!progress_) return;
  std::ostringstream m;
  m << "depth " << -(sim.projectile().position.y() - sim.projectile().radius) << " m, V_y "
    << sim.projectile().velocity.y() << " m/s";
  const Communicator& comm = sim.comm();
  if (comm.size() > 1) {
    // Collective: every rank reaches this report at the same step.
    const auto owned = static_cast<double>(sim.grains().owned());
    double grains[2] = {owned, owned};
    comm.max(&grains[0], 1);
    comm.sum(&grains[1], 1);
    m << ", " << comm.size() << " ranks, grains per rank max " << grains[0] << " / mean "
      << grains[1] / comm.size();
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double end = impact_end_estimate(sim.time(), sim.projectile().velocity.norm(),
                                         impact_speed_, stop_.below_since(), rule_.rest_speed,
                                         rule_.rest_duration, rule_.max_time);
  if (end > 0.0) m << ", expected to stop at t = " << 1e3 * end << " ms";
  progress_({"impact", sim.step_count(), sim.time(), wall, fraction_of(sim.time(), end), m.str()});
}

void ProgressReporter::finish(const KinematicsSeries& final) const {
  if (kinematics_) kinematics_(final, reported_samples_);
}

}  // namespace crater
