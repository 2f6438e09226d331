#include "crater/observers/stop_estimate.hpp"

#include <algorithm>
#include <cmath>

namespace crater {

double impact_end_estimate(double t, double speed, double v_p, double below_since,
                           double rest_speed, double rest_duration, double max_time) {
  if (!(t > 0.0)) return -1.0;
  double end;
  if (below_since >= 0.0) {
    end = below_since + rest_duration;
  } else {
    const double deceleration = (v_p - speed) / t;
    if (!(deceleration > 0.0)) return -1.0;
    end = t + std::max(0.0, speed - rest_speed) / deceleration + rest_duration;
  }
  return std::clamp(end, t, max_time);
}

double calm_end_estimate(double t0, double e0, double t1, double e1, double threshold,
                         double min_time, double max_time) {
  if (!(t1 > t0) || !(e0 > 0.0) || !(e1 > 0.0) || !(threshold > 0.0)) return -1.0;
  const double rate = std::log(e0 / e1) / (t1 - t0);  // 1/s
  if (e1 <= threshold) return std::clamp(std::max(t1, min_time), t1, max_time);
  if (!(rate > 0.0)) return -1.0;
  const double end = t1 + std::log(e1 / threshold) / rate;
  return std::clamp(std::max(end, min_time), t1, max_time);
}

double fraction_of(double elapsed, double end) {
  if (!(end > 0.0)) return -1.0;
  return std::clamp(elapsed / end, 0.0, 0.99);
}

}  // namespace crater
