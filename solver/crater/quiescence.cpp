#include "crater/quiescence.hpp"

namespace crater {

QuiescenceTracker::QuiescenceTracker(const QuiescenceSettings& settings, double gravity)
    : settings_(settings),
      speed_sq_(settings.speed * settings.speed),
      force_per_mass_(settings.force_fraction * gravity) {}

bool QuiescenceTracker::fast(const Particles& g, std::size_t i) const {
  return g.velocity[i].squaredNorm() > speed_sq_ ||
         g.angular_velocity[i].squaredNorm() * g.radius[i] * g.radius[i] > speed_sq_;
}

// A pair (i, j) of owned grains where one changed state and the other sleeps (after the change)
// is evaluated as it stands; both are at rest, so there is no damping and no history increment.
void QuiescenceTracker::transfer_frozen_pairs(Particles& g, NeighborList& list, const ContactParameters& p,
                                       double sign) const {
  const std::size_t n = g.owned();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = list.offset[i]; k < list.offset[i + 1]; ++k) {
      const std::uint32_t j = list.partner[k];
      if (j >= n || !(changed_[i] || changed_[j])) continue;
      const bool i_counts = g.asleep[i] && (sign > 0 ? g.asleep[j] : changed_[j] && !changed_[i]);
      const bool j_counts = g.asleep[j] && (sign > 0 ? g.asleep[i] : changed_[i] && !changed_[j]);
      if (!i_counts && !j_counts) continue;
      const auto out = evaluate_pair_now(g, i, j, p, list.history[k]);
      if (!out) continue;
      if (i_counts) {
        g.frozen_force[i] += sign * out->force_on_i;
        g.frozen_torque[i] += sign * out->torque_on_i;
      }
      if (j_counts) {
        g.frozen_force[j] -= sign * out->force_on_i;
        g.frozen_torque[j] += sign * out->torque_on_j;
      }
    }
  }
}

void QuiescenceTracker::wake_disturbed(Particles& g, NeighborList& list, const ProjectileNeighbors& near_projectile,
                                const ContactParameters& p) {
  const std::size_t n = g.owned();
  changed_.assign(n, 0);
  for (const std::uint32_t i : near_projectile.grains) changed_[i] = g.asleep[i];
  for (std::size_t i = 0; i < n; ++i) {
    if (!g.asleep[i]) continue;
    const double limit = force_per_mass_ * g.mass[i];
    if ((g.force[i] + g.frozen_force[i]).squaredNorm() > limit * limit) changed_[i] = 1;
  }
  // Sleepers are at rest, so a pair with a fast member has at most one sleeper to wake.
  for (std::size_t i = 0; i < n; ++i) {
    const bool i_fast = !g.asleep[i] && fast(g, i);
    for (std::size_t k = list.offset[i]; k < list.offset[i + 1]; ++k) {
      const std::uint32_t j = list.partner[k];
      if (g.asleep[i] && fast(g, j)) changed_[i] = 1;
      if (i_fast && j < n && g.asleep[j]) changed_[j] = 1;
    }
  }
  bool any = false;
  for (std::size_t i = 0; i < n; ++i) {
    if (!changed_[i]) continue;
    any = true;
    g.asleep[i] = 0;
    g.quiet_steps[i] = 0;
    g.force[i] += g.frozen_force[i];
    g.torque[i] += g.frozen_torque[i];
    g.frozen_force[i].setZero();
    g.frozen_torque[i].setZero();
  }
  // A woken grain's contacts with sleepers are evaluated from the next step on.
  if (any) transfer_frozen_pairs(g, list, p, -1.0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!g.asleep[i]) continue;
    g.force[i].setZero();
    g.torque[i].setZero();
  }
}

std::size_t QuiescenceTracker::sleep_quiet(Particles& g, NeighborList& list, const ProjectileNeighbors& near_projectile,
                                    const ContactParameters& p) {
  const std::size_t n = g.owned();
  changed_.assign(n, 0);
  for (const std::uint32_t i : near_projectile.grains) g.quiet_steps[i] = -1;  // never quiet
  std::size_t awake = 0;
  bool any = false;
  for (std::size_t i = 0; i < n; ++i) {
    if (g.asleep[i]) continue;
    const double limit = force_per_mass_ * g.mass[i];
    const bool quiet = !fast(g, i) && g.force[i].squaredNorm() < limit * limit;
    g.quiet_steps[i] = quiet ? g.quiet_steps[i] + 1 : 0;
    if (g.quiet_steps[i] < settings_.quiet_steps) {
      ++awake;
      continue;
    }
    any = true;
    changed_[i] = 1;
    g.asleep[i] = 1;
    g.velocity[i].setZero();
    g.angular_velocity[i].setZero();
    g.force[i].setZero();
    g.torque[i].setZero();
  }
  // Its contacts with sleepers (old or new) are frozen from the next step on.
  if (any) transfer_frozen_pairs(g, list, p, +1.0);
  return awake;
}

}  // namespace crater
