#include "crater/simulation/quiescence.hpp"

namespace crater {

QuiescenceTracker::QuiescenceTracker(const QuiescenceSettings& settings, double gravity)
    : settings_(settings),
      speed_sq_(settings.speed * settings.speed),
      force_per_mass_(settings.force_fraction * gravity) {}

bool QuiescenceTracker::fast(const Particles& g, std::size_t i) const {
  return g.velocity[i].squaredNorm() > speed_sq_ ||
         g.angular_velocity[i].squaredNorm() * g.radius[i] * g.radius[i] > speed_sq_;
}

void QuiescenceTracker::index(const NeighborList& list, std::size_t owned) {
  incoming_offset_.assign(owned + 1, 0);
  if (list.offset.size() != owned + 1) return;
  for (std::size_t i = 0; i < owned; ++i) {
    for (std::size_t k = list.offset[i]; k < list.offset[i + 1]; ++k) {
      const std::uint32_t j = list.partner[k];
      if (j < owned) ++incoming_offset_[j + 1];
    }
  }
  for (std::size_t j = 0; j < owned; ++j) incoming_offset_[j + 1] += incoming_offset_[j];
  incoming_slot_.resize(incoming_offset_[owned]);
  incoming_row_.resize(incoming_offset_[owned]);
  std::vector<std::size_t> fill(incoming_offset_.begin(), incoming_offset_.end() - 1);
  for (std::size_t i = 0; i < owned; ++i) {
    for (std::size_t k = list.offset[i]; k < list.offset[i + 1]; ++k) {
      const std::uint32_t j = list.partner[k];
      if (j >= owned) continue;
      incoming_slot_[fill[j]] = k;
      incoming_row_[fill[j]++] = static_cast<std::uint32_t>(i);
    }
  }
}

template <class Visit>
void QuiescenceTracker::for_each_owned_pair_of(std::size_t c, const NeighborList& list,
                                               Visit&& visit) const {
  const std::size_t n = incoming_offset_.size() - 1;
  for (std::size_t k = list.offset[c]; k < list.offset[c + 1]; ++k) {
    if (list.partner[k] < n) visit(c, list.partner[k], k);
  }
  for (std::size_t m = incoming_offset_[c]; m < incoming_offset_[c + 1]; ++m) {
    visit(incoming_row_[m], c, incoming_slot_[m]);
  }
}

// A pair (i, j) of owned grains where one changed state and the other sleeps (after the change)
// is evaluated as it stands; both are at rest, so there is no damping and no history increment.
// A pair whose grains both changed is handled once, from its row grain.
void QuiescenceTracker::transfer_frozen_pairs(Particles& g, NeighborList& list,
                                              const ContactParameters& p, double sign) const {
  for (const std::size_t c : changed_list_) {
    for_each_owned_pair_of(c, list, [&](std::size_t i, std::size_t j, std::size_t k) {
      if (changed_[i] && changed_[j] && c != i) return;
      const bool i_counts =
          g.asleep[i] && (sign > 0 ? g.asleep[j] != 0 : changed_[j] && !changed_[i]);
      const bool j_counts =
          g.asleep[j] && (sign > 0 ? g.asleep[i] != 0 : changed_[i] && !changed_[j]);
      if (!i_counts && !j_counts) return;
      const auto out = evaluate_pair_now(g, i, j, p, list.history_or_none(k));
      if (!out) return;
      if (i_counts) {
        g.frozen_force[i] += sign * out->force_on_i;
        g.frozen_torque[i] += sign * out->torque_on_i;
      }
      if (j_counts) {
        g.frozen_force[j] -= sign * out->force_on_i;
        g.frozen_torque[j] += sign * out->torque_on_j;
      }
    });
  }
}

std::optional<SleeperWake> QuiescenceTracker::pair_loop_view(const Particles& g) {
  fast_.resize(g.size());
  for (std::size_t i = 0; i < g.size(); ++i) fast_[i] = fast(g, i);
  changed_.assign(g.owned(), 0);
  return SleeperWake{fast_, changed_};
}

// One pass over the sleepers: those marked by the pair loop or the projectile's list, or with a
// net force above the limit, wake with their frozen force restored; the others are held.
void QuiescenceTracker::wake_disturbed(Particles& g, NeighborList& list,
                                       const ProjectileNeighbors& near_projectile,
                                       const ContactParameters& p) {
  const std::size_t n = g.owned();
  // The pair loop of this step's forces (pair_loop_view) left its marks in changed_.
  if (changed_.size() != n) changed_.assign(n, 0);
  for (const std::uint32_t i : near_projectile.grains) changed_[i] |= g.asleep[i];
  changed_list_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    if (!g.asleep[i]) continue;
    const double limit = force_per_mass_ * g.mass[i];
    if (!changed_[i] && (g.force[i] + g.frozen_force[i]).squaredNorm() <= limit * limit) {
      g.force[i].setZero();
      g.torque[i].setZero();
      continue;
    }
    changed_[i] = 1;
    changed_list_.push_back(i);
    g.asleep[i] = 0;
    g.quiet_steps[i] = 0;
    g.force[i] += g.frozen_force[i];
    g.torque[i] += g.frozen_torque[i];
    g.frozen_force[i].setZero();
    g.frozen_torque[i].setZero();
  }
  // A woken grain's contacts with sleepers are evaluated from the next step on.
  transfer_frozen_pairs(g, list, p, -1.0);
}

std::size_t QuiescenceTracker::sleep_quiet(Particles& g, NeighborList& list,
                                           const ProjectileNeighbors& near_projectile,
                                           const ContactParameters& p) {
  const std::size_t n = g.owned();
  changed_.assign(n, 0);
  changed_list_.clear();
  for (const std::uint32_t i : near_projectile.grains) g.quiet_steps[i] = -1;  // never quiet
  std::size_t awake = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (g.asleep[i]) continue;
    const double limit = force_per_mass_ * g.mass[i];
    const bool quiet = !fast(g, i) && g.force[i].squaredNorm() < limit * limit;
    g.quiet_steps[i] = quiet ? g.quiet_steps[i] + 1 : 0;
    if (g.quiet_steps[i] < settings_.quiet_steps) {
      ++awake;
      continue;
    }
    changed_[i] = 1;
    changed_list_.push_back(i);
    g.asleep[i] = 1;
    g.frozen_force[i].setZero();  // filled with its sleeping pairs below
    g.frozen_torque[i].setZero();
    g.velocity[i].setZero();
    g.angular_velocity[i].setZero();
    g.force[i].setZero();
    g.torque[i].setZero();
  }
  // Its contacts with sleepers (old or new) are frozen from the next step on.
  transfer_frozen_pairs(g, list, p, +1.0);
  return awake;
}

void QuiescenceTracker::kicked(StepState& s) {
  grain_steps_ += static_cast<std::int64_t>(s.grains.owned());
  awake_grain_steps_ += static_cast<std::int64_t>(
      sleep_quiet(s.grains, s.neighbors, s.near_projectile, s.model.grain_grain));
}

double QuiescenceTracker::awake_fraction(const Communicator& comm) const {
  double sums[2] = {static_cast<double>(awake_grain_steps_), static_cast<double>(grain_steps_)};
  comm.sum(sums, 2);
  return sums[1] > 0.0 ? sums[0] / sums[1] : 1.0;
}

}  // namespace crater
