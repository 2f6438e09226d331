// Observer of the projectile: a full-resolution record of its vertical motion (for δ, t_c,
// a_y,peak, rebound) and vector samples at the output interval (for the results file).
#pragma once

#include <cstdint>
#include <vector>

#include "crater/state/projectile.hpp"
#include "crater/state/run_result.hpp"

namespace crater {

class ProjectileProbe {
 public:
  // Everything the probe has recorded and is waiting for (a checkpoint's state).
  struct State {
    double next_sample = 0.0;
    double last_time = 0.0;
    KinematicsSeries samples;
    std::vector<double> time, bottom, vy, ay, speed;
    Vec3 angle = Vec3::Zero();
    double angle_total = 0.0;
  };

  ProjectileProbe(double sample_interval, const Vec3& gravity)
      : sample_interval_(sample_interval), gravity_(gravity) {}

  // Called after every step; t is the time since first touch.
  void observe(const ProjectileState& p, double t, std::int64_t step);

  const KinematicsSeries& samples() const { return samples_; }
  const std::vector<double>& time() const { return time_; }
  const std::vector<double>& bottom_height() const { return bottom_; }  // y_p − R_p
  const std::vector<double>& vertical_velocity() const { return vy_; }
  const std::vector<double>& vertical_acceleration() const { return ay_; }  // F_p,y / m_p
  const std::vector<double>& speed() const { return speed_; }
  const Vec3& revolution_angle() const { return angle_; }
  double revolution_angle_total() const { return angle_total_; }
  State state() const {
    return {next_sample_, last_time_, samples_, time_,  bottom_,
            vy_,          ay_,        speed_,   angle_, angle_total_};
  }
  void restore(const State& s) {
    next_sample_ = s.next_sample;
    last_time_ = s.last_time;
    samples_ = s.samples;
    time_ = s.time;
    bottom_ = s.bottom;
    vy_ = s.vy;
    ay_ = s.ay;
    speed_ = s.speed;
    angle_ = s.angle;
    angle_total_ = s.angle_total;
  }

 private:
  double sample_interval_;
  Vec3 gravity_;
  double next_sample_ = 0.0;
  double last_time_ = 0.0;
  KinematicsSeries samples_;
  std::vector<double> time_, bottom_, vy_, ay_, speed_;
  Vec3 angle_ = Vec3::Zero();
  double angle_total_ = 0.0;
};

// δ, t_c (and robust companions), rebound and a_y,peak from the record (PHYSICS.md definitions).
ImpactObservables projectile_observables(const ProjectileProbe& probe, double impact_speed,
                                         double gravity, double acceleration_window);

}  // namespace crater
