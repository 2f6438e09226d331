#include "crater/diagnostics/projectile_probe.hpp"

#include <algorithm>
#include <cmath>

namespace crater {

void ProjectileProbe::observe(const ProjectileState& p, double t, std::int64_t step) {
  const Vec3 accel = p.contact_force / p.mass + gravity_;
  if (!time_.empty()) {
    const double dt = t - last_time_;
    angle_ += p.angular_velocity * dt;
    angle_total_ += p.angular_velocity.norm() * dt;
  }
  last_time_ = t;
  time_.push_back(t);
  bottom_.push_back(p.position.y() - p.radius);
  vy_.push_back(p.velocity.y());
  ay_.push_back(accel.y());
  speed_.push_back(p.velocity.norm());
  if (t + 1e-12 >= next_sample_) {
    samples_.step.push_back(step);
    samples_.time.push_back(t);
    samples_.position.push_back(p.position);
    samples_.velocity.push_back(p.velocity);
    samples_.acceleration.push_back(accel);
    samples_.angular_velocity.push_back(p.angular_velocity);
    samples_.contact_force.push_back(p.contact_force);
    next_sample_ += sample_interval_;
  }
}

namespace {

// Maximum of a boxcar average of width `window` (in samples, at least 1).
double peak_of_moving_average(const std::vector<double>& x, std::size_t window) {
  window = std::clamp<std::size_t>(window, 1, std::max<std::size_t>(x.size(), 1));
  double sum = 0.0, best = -INFINITY;
  for (std::size_t k = 0; k < x.size(); ++k) {
    sum += x[k];
    if (k >= window) sum -= x[k - window];
    if (k + 1 >= window) best = std::max(best, sum / static_cast<double>(window));
  }
  return x.empty() ? 0.0 : best;
}

}  // namespace

ImpactObservables projectile_observables(const ProjectileProbe& probe, double impact_speed,
                                         double gravity, double acceleration_window) {
  ImpactObservables o;
  o.impact_speed = impact_speed;
  const auto& t = probe.time();
  const auto& y = probe.bottom_height();
  const auto& vy = probe.vertical_velocity();
  if (t.size() < 2) return o;
  const double y_touch = y.front();
  const double y_final = y.back();
  const auto deepest = std::min_element(y.begin(), y.end());
  o.penetration_depth = -y_final;  // surface at y = 0
  o.max_depth = -*deepest;
  o.rebound = y_final - *deepest;

  // t_c: first zero of V_y after touch (interpolated between steps); censored when there is none.
  o.stopping_time = t.back();
  o.stopping_time_censored = true;
  for (std::size_t k = 1; k < t.size(); ++k) {
    if (vy[k - 1] < 0.0 && vy[k] >= 0.0) {
      o.stopping_time = t[k - 1] + (t[k] - t[k - 1]) * (-vy[k - 1]) / (vy[k] - vy[k - 1]);
      o.stopping_time_censored = false;
      break;
    }
  }
  // Robust companions: 90 % of the final depth below the touch point, and the time after
  // which |V| stays below 1 % of V_p.
  const double target = y_touch - 0.9 * (y_touch - y_final);
  o.stopping_time_90 = t.back();
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (y[k] <= target) {
      o.stopping_time_90 = t[k];
      break;
    }
  }
  o.rest_time = 0.0;
  const auto& speed = probe.speed();
  for (std::size_t k = t.size(); k-- > 0;) {
    if (speed[k] >= 0.01 * impact_speed) {
      o.rest_time = t[std::min(k + 1, t.size() - 1)];
      break;
    }
  }
  const double dt = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
  const auto peak_g = [&](double window) {
    const auto samples = static_cast<std::size_t>(std::llround(window / dt));
    return peak_of_moving_average(probe.vertical_acceleration(), samples) / gravity;
  };
  o.peak_acceleration_g = peak_g(acceleration_window);
  o.peak_acceleration_50us_g = peak_g(50e-6);
  o.peak_acceleration_100us_g = peak_g(100e-6);
  o.peak_acceleration_200us_g = peak_g(200e-6);
  o.revolution_angle = probe.revolution_angle();
  o.revolution_angle_total = probe.revolution_angle_total();
  return o;
}

}  // namespace crater
