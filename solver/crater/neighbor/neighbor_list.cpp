#include "crater/neighbor/neighbor_list.hpp"

#include <algorithm>
#include <unordered_map>

namespace crater {

namespace {

double largest_radius(const Particles& grains) {
  double r = 0.0;
  for (double ri : grains.radius) r = std::max(r, ri);
  return r;
}

// Histories are stored as seen from the grain with the smaller global id (the relative motion of
// a pair is i relative to j, so the other point of view flips both vectors).
ContactHistory as_seen_from(bool smaller_id_is_i, const ContactHistory& h) {
  if (smaller_id_is_i) return h;
  return ContactHistory{-h.shear, -h.rolling};
}

}  // namespace

void NeighborList::rebuild(const Particles& grains) {
  const bool same_order = built_ids_ == grains.id;
  std::vector<PairContactRecord> kept;
  if (!same_order) kept = active_contacts(grains);
  NeighborList old(skin_, search_);
  if (same_order) {
    old.offset.swap(offset);
    old.partner.swap(partner);
    old.history.swap(history);
    old.touching.swap(touching);
  }
  if (search_ == PairSearch::kCellList) {
    build_cell_list(grains);
  } else {
    build_brute_force(grains);
  }
  history.assign(partner.size(), ContactHistory{});
  touching.assign(partner.size(), 0);
  if (same_order) {
    carry_over_histories(old);
  } else {
    restore_contacts(grains, kept);
  }
  reference_position_.assign(grains.position.begin(), grains.position.end());
  built_ids_ = grains.id;
  ++builds_;
}

// Both lists hold each row's partners in increasing index order, so one forward walk per row
// pairs every surviving entry with its old history.
void NeighborList::carry_over_histories(const NeighborList& old) {
  if (old.offset.size() != offset.size()) return;
  for (std::size_t i = 0; i + 1 < offset.size(); ++i) {
    std::size_t o = old.offset[i];
    const std::size_t o_end = old.offset[i + 1];
    for (std::size_t k = offset[i]; k < offset[i + 1] && o < o_end; ++k) {
      while (o < o_end && old.partner[o] < partner[k]) ++o;
      if (o < o_end && old.partner[o] == partner[k]) {
        history[k] = old.history[o];
        touching[k] = old.touching[o];
      }
    }
  }
}

void NeighborList::build_cell_list(const Particles& grains) {
  const std::size_t n = grains.size();
  grid_.build(grains.position, n, 2.0 * largest_radius(grains) + skin_);
  offset.assign(n + 1, 0);
  partner.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& xi = grains.position[i];
    const double ri = grains.radius[i];
    grid_.for_each_near(xi, [&](std::uint32_t j) {
      if (j <= i) return;
      const double reach = ri + grains.radius[j] + skin_;
      if ((xi - grains.position[j]).squaredNorm() < reach * reach) partner.push_back(j);
    });
    // Sorted partners walk memory forwards in the force loop.
    std::sort(partner.begin() + static_cast<std::ptrdiff_t>(offset[i]), partner.end());
    offset[i + 1] = partner.size();
  }
}

void NeighborList::build_brute_force(const Particles& grains) {
  const std::size_t n = grains.size();
  offset.assign(n + 1, 0);
  partner.clear();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const double reach = grains.radius[i] + grains.radius[j] + skin_;
      if ((grains.position[i] - grains.position[j]).squaredNorm() < reach * reach) {
        partner.push_back(static_cast<std::uint32_t>(j));
      }
    }
    offset[i + 1] = partner.size();
  }
}

double NeighborList::max_displacement(const Particles& grains) const {
  if (reference_position_.size() != grains.size()) return skin_ + 1.0;  // never built
  double max_sq = 0.0;
  for (std::size_t i = 0; i < grains.size(); ++i) {
    max_sq = std::max(max_sq, (grains.position[i] - reference_position_[i]).squaredNorm());
  }
  return std::sqrt(max_sq);
}

bool NeighborList::needs_rebuild(const Particles& grains) const {
  return 2.0 * max_displacement(grains) > skin_;
}

std::vector<PairContactRecord> NeighborList::active_contacts(const Particles& grains) const {
  std::vector<PairContactRecord> records;
  if (offset.size() != grains.size() + 1) return records;
  for (std::size_t i = 0; i < grains.size(); ++i) {
    for (std::size_t k = offset[i]; k < offset[i + 1]; ++k) {
      if (!touching[k] && !history[k].is_active()) continue;
      const std::int64_t a = grains.id[i], b = grains.id[partner[k]];
      records.push_back({std::min(a, b), std::max(a, b), as_seen_from(a <= b, history[k])});
    }
  }
  return records;
}

void NeighborList::restore_contacts(const Particles& grains,
                                    const std::vector<PairContactRecord>& records) {
  if (records.empty()) return;
  std::unordered_map<std::uint64_t, const PairContactRecord*> by_pair;
  by_pair.reserve(records.size() * 2);
  for (const auto& r : records) by_pair.emplace(pair_key(r.id_a, r.id_b), &r);
  for (std::size_t i = 0; i < grains.size(); ++i) {
    for (std::size_t k = offset[i]; k < offset[i + 1]; ++k) {
      const auto found = by_pair.find(pair_key(grains.id[i], grains.id[partner[k]]));
      if (found == by_pair.end()) continue;
      history[k] = as_seen_from(grains.id[i] <= grains.id[partner[k]], found->second->history);
      touching[k] = 1;
    }
  }
}

}  // namespace crater
