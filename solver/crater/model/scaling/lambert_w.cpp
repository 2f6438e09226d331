#include "crater/model/scaling/lambert_w.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace crater::scaling {

// Halley's iteration, started from the branch-point expansion below 0 and from Winitzki's
// approximation above it.
double lambert_w0(double x) {
  const double branch = -1.0 / std::numbers::e;
  if (!(x >= branch)) throw std::domain_error("lambert_w0: argument below -1/e");
  double w;
  if (x < 0.0) {
    w = std::sqrt(2.0 * (1.0 + std::numbers::e * x)) - 1.0;
  } else {
    const double l = std::log1p(x);
    w = l * (1.0 - std::log1p(l) / (2.0 + l));
  }
  for (int k = 0; k < 60; ++k) {
    const double e = std::exp(w);
    const double f = w * e - x;
    if (f == 0.0 || w <= -1.0) break;
    const double step = f / (e * (w + 1.0) - (w + 2.0) * f / (2.0 * w + 2.0));
    w -= step;
    if (std::abs(step) <= 1e-15 * (1.0 + std::abs(w))) break;
  }
  return w;
}

}  // namespace crater::scaling
