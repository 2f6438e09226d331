#include "crater/neighbor/hot_grains.hpp"

#include <algorithm>
#include <cmath>

namespace crater {

HotGrainRule hot_grain_rule(const ProjectileState& projectile, double fastest, double factor,
                            double hot_skin, double largest_radius) {
  HotGrainRule rule;
  rule.speed_threshold = fastest / factor;
  rule.center = projectile.position;
  rule.reach = projectile.radius + hot_skin + 4.0 * largest_radius;
  return rule;
}

std::vector<std::uint8_t> hot_grain_flags(const Particles& grains, const HotGrainRule& rule) {
  std::vector<std::uint8_t> hot(grains.size());
  const double v_sq = rule.speed_threshold * rule.speed_threshold;
  for (std::size_t i = 0; i < grains.size(); ++i) {
    const double near = rule.reach + grains.radius[i];
    hot[i] = grains.velocity[i].squaredNorm() > v_sq ||
             (grains.position[i] - rule.center).squaredNorm() < near * near;
  }
  return hot;
}

double fastest_speed(const Particles& grains, const ProjectileState& projectile) {
  double v_sq = projectile.velocity.squaredNorm();
  for (std::size_t i = 0; i < grains.owned(); ++i) {
    v_sq = std::max(v_sq, grains.velocity[i].squaredNorm());
  }
  return std::sqrt(v_sq);
}

}  // namespace crater
