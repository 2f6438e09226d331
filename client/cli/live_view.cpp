#include "live_view.hpp"

#include <cstdio>
#include <string>

namespace crater_cli {

namespace v1 = crater::v1;

void LiveView::show(const v1::JobEvent& e) {
  switch (e.kind_case()) {
    case v1::JobEvent::kState:
      end_line();
      std::printf("[%llu] %s%s%s%s\n", static_cast<unsigned long long>(e.seq()),
                  v1::JobState_Name(e.state().state()).c_str(),
                  e.state().phase().empty() ? "" : " (", e.state().phase().c_str(),
                  e.state().phase().empty() ? "" : ")");
      if (!e.state().reason().empty()) std::printf("    reason: %s\n", e.state().reason().c_str());
      break;
    case v1::JobEvent::kProgress:
      progress_ = e.progress();
      redraw();
      break;
    case v1::JobEvent::kKinematics:
      kinematics_ = e.kinematics();
      redraw();
      break;
    case v1::JobEvent::kSummary: {
      end_line();
      const auto& s = e.summary();
      std::printf(
          "delta = %.2f mm, D_c = %.1f mm (D_0 = %.1f mm), t_c = %.1f ms, a_y,peak = %.1f g\n",
          1e3 * s.penetration_depth_m(), 1e3 * s.crater_diameter_m(),
          1e3 * s.crater_diameter_zero_m(), 1e3 * s.stopping_time_s(), s.peak_acceleration_g());
      for (const auto& w : s.warnings()) std::printf("warning: %s\n", w.c_str());
      break;
    }
    default:
      break;
  }
  std::fflush(stdout);
}

void LiveView::end_line() {
  if (open_) std::printf("\n");
  open_ = false;
}

void LiveView::redraw() {
  const double f = progress_.fraction_done();
  const int filled = f < 0 ? 0 : static_cast<int>(f * 20 + 0.5);
  const std::string bar = std::string(static_cast<std::size_t>(filled), '#') +
                          std::string(static_cast<std::size_t>(20 - filled), '.');
  std::printf("\r%-6s [%s] t = %7.4f s", progress_.phase().c_str(), bar.c_str(),
              progress_.simulated_time_s());
  // The solver writes 0 steps/s and ETA -1 before its first measurement: show nothing then.
  if (progress_.steps_per_second() > 0.0)
    std::printf("  %6.0f steps/s", progress_.steps_per_second());
  if (progress_.eta_seconds() >= 0.0) std::printf("  ETA %5.0f s", progress_.eta_seconds());
  const int n = kinematics_.time_s_size();
  if (progress_.phase() == "impact" && n > 0) {
    // Depth of the projectile's bottom below the bed's surface (y = 0).
    const double depth = projectile_radius_ - kinematics_.position_m(3 * (n - 1) + 1);
    const double vy = kinematics_.velocity_m_s(3 * (n - 1) + 1);
    const double ay = kinematics_.acceleration_m_s2(3 * (n - 1) + 1);
    std::printf("  depth %6.2f mm  V_y %6.3f m/s  a_y/g %6.2f", 1e3 * depth, vy, ay / gravity_);
  }
  std::printf("   ");
  open_ = true;
}

}  // namespace crater_cli
