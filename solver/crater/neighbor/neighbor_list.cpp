#include "crater/neighbor/neighbor_list.hpp"

#include <algorithm>
#include <stdexcept>

#include "crater/neighbor/pair_record_index.hpp"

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

void NeighborList::rebuild(const Particles& grains,
                           const std::vector<PairContactRecord>* handed_over) {
  const bool carry_rows = handed_over == nullptr && same_owned_order(grains);
  if (handed_over == nullptr && !carry_rows && springs.size() > free_springs_.size()) {
    throw std::logic_error("neighbour list: grains were reordered; hand their histories over");
  }
  NeighborList old(skin_, search_);
  if (carry_rows) swap_pairs_into(old);
  build_pairs(grains);
  if (carry_rows) carry_over_histories(old, built_ids_, grains);
  if (handed_over != nullptr) restore_contacts(grains, *handed_over);
  remember_build(grains);
}

void NeighborList::rebuild_carrying(const Particles& grains,
                                    const std::vector<PairContactRecord>& arrived) {
  const bool same_order = same_owned_order(grains);
  const std::vector<std::int64_t> old_ids = std::move(built_ids_);
  const std::size_t old_owned = built_owned_;
  NeighborList old(skin_, search_);
  swap_pairs_into(old);
  build_pairs(grains);
  if (same_order) {
    carry_over_histories(old, old_ids, grains);
  } else if (old.offset.size() == old_owned + 1) {
    carry_over_by_ids(old, old_ids, old_owned, grains);
  }
  fill_from_records(grains, arrived);
  remember_build(grains);
}

// The pairs of the grains as they stand, with empty histories.
void NeighborList::build_pairs(const Particles& grains) {
  if (search_ == PairSearch::kCellList) {
    build_cell_list(grains);
  } else {
    build_brute_force(grains);
  }
  spring_of.resize(partner.size());
  end_all_contacts();
  last_pair_count_ = partner.size();
}

// Room for the last build's pairs and a sixteenth more, so that the list, rebuilt into a fresh
// array, is not grown by doubling (which can leave half of it allocated and unused).
void NeighborList::start_partners(std::size_t rows) {
  offset.assign(rows + 1, 0);
  partner.clear();
  partner.reserve(last_pair_count_ + last_pair_count_ / 16);
}

// What the next build compares against: the owned grains' positions and every entry's id.
void NeighborList::remember_build(const Particles& grains) {
  reference_position_.assign(grains.position.begin(),
                             grains.position.begin() + static_cast<std::ptrdiff_t>(grains.owned()));
  built_ids_ = grains.id;
  built_owned_ = grains.owned();
}

void NeighborList::swap_pairs_into(NeighborList& old) {
  old.offset.swap(offset);
  old.partner.swap(partner);
  old.spring_of.swap(spring_of);
  old.springs.swap(springs);
  old.free_springs_.swap(free_springs_);
  // The contacts come back in about the same number: room for a sixteenth more.
  springs.reserve(old.springs.size() + old.springs.size() / 16);
}

void NeighborList::end_all_contacts() {
  std::fill(spring_of.begin(), spring_of.end(), kNoSpring);
  springs.clear();
  free_springs_.clear();
}

bool NeighborList::same_owned_order(const Particles& grains) const {
  return built_owned_ == grains.owned() && offset.size() == grains.owned() + 1 &&
         std::equal(grains.id.begin(),
                    grains.id.begin() + static_cast<std::ptrdiff_t>(grains.owned()),
                    built_ids_.begin());
}

// Row i holds the same grain before and after; its partners are matched by global id (ghosts
// may come back in another order). Rows are short, so a linear search per entry is cheapest.
void NeighborList::carry_over_histories(const NeighborList& old,
                                        const std::vector<std::int64_t>& old_ids,
                                        const Particles& grains) {
  for (std::size_t i = 0; i + 1 < offset.size(); ++i) {
    for (std::size_t o = old.offset[i]; o < old.offset[i + 1]; ++o) {
      if (!old.touching(o)) continue;
      const std::int64_t partner_id = old_ids[old.partner[o]];
      for (std::size_t k = offset[i]; k < offset[i + 1]; ++k) {
        if (grains.id[partner[k]] != partner_id) continue;
        start_contact(k, old.history(o));
        break;
      }
    }
  }
}

namespace {

// Index in `list`'s row `row` of the partner whose id (by `ids`) is `id`, or SIZE_MAX.
std::size_t find_partner(const NeighborList& list, const std::vector<std::int64_t>& ids,
                         std::size_t row, std::int64_t id) {
  for (std::size_t o = list.offset[row]; o < list.offset[row + 1]; ++o) {
    if (ids[list.partner[o]] == id) return o;
  }
  return SIZE_MAX;
}

}  // namespace

// A pair of grains a, b lives in the row of one of them (the one earlier in storage, or the
// owned one of an owned–ghost pair), so it is looked for in a's old row, then in b's. Its
// history is stored as seen from the row's grain: from the other row it is flipped, exactly as
// a record taken from one row and restored into the other would be (as_seen_from twice), and it
// is marked touching as a restored record is. Rows are short, so a linear search per entry.
void NeighborList::carry_over_by_ids(const NeighborList& old,
                                     const std::vector<std::int64_t>& old_ids,
                                     std::size_t old_owned, const Particles& grains) {
  std::int64_t max_id = -1;
  for (std::size_t o = 0; o < old_owned; ++o) max_id = std::max(max_id, old_ids[o]);
  old_row_of_id_.assign(static_cast<std::size_t>(max_id + 1), -1);
  for (std::size_t o = 0; o < old_owned; ++o) {
    old_row_of_id_[static_cast<std::size_t>(old_ids[o])] = static_cast<std::int64_t>(o);
  }
  const auto old_row = [&](std::int64_t id) {
    return id <= max_id ? old_row_of_id_[static_cast<std::size_t>(id)] : std::int64_t{-1};
  };
  for (std::size_t i = 0; i + 1 < offset.size(); ++i) {
    const std::int64_t a = grains.id[i], row_a = old_row(a);
    for (std::size_t k = offset[i]; k < offset[i + 1]; ++k) {
      const std::int64_t b = grains.id[partner[k]];
      std::size_t o = SIZE_MAX;
      bool flipped = false;
      if (row_a >= 0) o = find_partner(old, old_ids, static_cast<std::size_t>(row_a), b);
      if (o == SIZE_MAX) {
        const std::int64_t row_b = old_row(b);
        if (row_b >= 0) o = find_partner(old, old_ids, static_cast<std::size_t>(row_b), a);
        flipped = true;
      }
      if (o == SIZE_MAX || !old.touching(o)) continue;
      start_contact(k, flipped ? as_seen_from(false, old.history(o)) : old.history(o));
    }
  }
}

// Records for the pairs the carried-over list left empty.
void NeighborList::fill_from_records(const Particles& grains,
                                     const std::vector<PairContactRecord>& records) {
  apply_records(grains, records, true);
}

// Rows exist for owned grains only. Ghosts come after the owned grains, so "j > i" takes every
// owned pair once and every owned–ghost pair once (its reaction is applied by the ghost's owner).
// The cells fit the plain reach; the few pairs only a hot grain's thick skin reaches are found
// around the hot grains first (hot_pairs) and merged into their rows.
void NeighborList::build_cell_list(const Particles& grains) {
  const std::size_t n = grains.owned();
  grid_.build(grains.position, grains.size(), 2.0 * largest_radius(grains) + skin_);
  const auto hot = hot_pairs(grains);
  auto next_hot = hot.begin();
  start_partners(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& xi = grains.position[i];
    const double ri = grains.radius[i];
    grid_.for_each_near(xi, [&](std::uint32_t j) {
      if (j <= i) return;
      const double reach = ri + grains.radius[j] + skin_;
      if ((xi - grains.position[j]).squaredNorm() < reach * reach) partner.push_back(j);
    });
    for (; next_hot != hot.end() && next_hot->first == i; ++next_hot) {
      partner.push_back(next_hot->second);
    }
    // Sorted partners walk memory forwards in the force loop.
    std::sort(partner.begin() + static_cast<std::ptrdiff_t>(offset[i]), partner.end());
    offset[i + 1] = partner.size();
  }
}

// Around each hot entry h, the partners j it reaches only with its thick skin:
// r_h + r_j + skin <= |x_h - x_j| < r_h + r_j + (s_h + s_j)/2. The pair goes in the row
// build_cell_list gives it (the owned one of the two earlier in storage; none if both are
// ghosts), a hot–hot pair is taken from its earlier grain only, and the list is sorted by row.
// The search spans two cells each way, which covers 2 r_max + hot skin while the hot skin is
// at most 2 r_max + skin wider than the plain one (checked here).
std::vector<std::pair<std::uint32_t, std::uint32_t>> NeighborList::hot_pairs(
    const Particles& grains) const {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  if (hot_.empty()) return pairs;
  if (hot_.size() != grains.size()) {
    throw std::logic_error("neighbour list: hot-grain flags do not match the grains");
  }
  if (2.0 * largest_radius(grains) + hot_skin_ > 2.0 * grid_.cell_size()) {
    throw std::invalid_argument("neighbour list: the hot skin is wider than 2 r_max + 2 skin");
  }
  const std::size_t n = grains.owned();
  for (std::size_t h = 0; h < hot_.size(); ++h) {
    if (!hot_[h]) continue;
    const Vec3& xh = grains.position[h];
    const double rh = grains.radius[h];
    grid_.for_each_within(xh, 2, [&](std::uint32_t j) {
      if (j == h || (hot_[j] && j < h)) return;
      const std::size_t row = std::min<std::size_t>(h, j), other = std::max<std::size_t>(h, j);
      if (row >= n) return;  // two ghosts: a pair of another rank
      const double plain = rh + grains.radius[j] + skin_;
      const double reach = rh + grains.radius[j] + 0.5 * (hot_skin_ + skin_of(j));
      const double d2 = (xh - grains.position[j]).squaredNorm();
      if (d2 >= plain * plain && d2 < reach * reach) {
        pairs.emplace_back(static_cast<std::uint32_t>(row), static_cast<std::uint32_t>(other));
      }
    });
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

void NeighborList::build_brute_force(const Particles& grains) {
  const std::size_t n = grains.owned();
  start_partners(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < grains.size(); ++j) {
      const double reach = grains.radius[i] + grains.radius[j] + 0.5 * (skin_of(i) + skin_of(j));
      if ((grains.position[i] - grains.position[j]).squaredNorm() < reach * reach) {
        partner.push_back(static_cast<std::uint32_t>(j));
      }
    }
    offset[i + 1] = partner.size();
  }
}

void NeighborList::set_hot_grains(std::vector<std::uint8_t> hot, double hot_skin) {
  if (!hot.empty() && hot_skin < skin_) {
    throw std::invalid_argument("neighbour list: the hot skin is thinner than the skin");
  }
  hot_ = std::move(hot);
  hot_skin_ = hot_.empty() ? 0.0 : hot_skin;
}

NeighborList::Motion NeighborList::motion_since_build(const Particles& grains) const {
  MotionGauge gauge = motion_gauge(grains.owned());
  for (std::size_t i = 0; i < grains.owned(); ++i) gauge.see(i, grains.position[i]);
  return gauge.motion();
}

ContactHistory NeighborList::history_seen_from_smaller_id(std::int64_t a, std::int64_t b,
                                                          std::size_t k) const {
  return as_seen_from(a <= b, history(k));
}

std::vector<PairContactRecord> NeighborList::active_contacts(const Particles& grains) const {
  return contacts_where(grains, [](std::size_t, std::uint32_t) { return true; });
}

std::vector<PairContactRecord> NeighborList::active_contacts_of(
    const Particles& grains, const std::vector<std::uint8_t>& leaving) const {
  const std::size_t owned = grains.owned();
  return contacts_where(grains, [&](std::size_t i, std::uint32_t j) {
    return leaving[i] || (j < owned && leaving[j]);
  });
}

void NeighborList::restore_contacts(const Particles& grains,
                                    const std::vector<PairContactRecord>& records) {
  apply_records(grains, records, false);
}

// Puts each pair's record (the first, of duplicates) onto its entry, or with `only_empty` onto
// the entries that hold no contact yet.
void NeighborList::apply_records(const Particles& grains,
                                 const std::vector<PairContactRecord>& records, bool only_empty) {
  if (records.empty()) return;
  const PairRecordIndex by_pair(records);
  for (std::size_t i = 0; i + 1 < offset.size(); ++i) {
    for (std::size_t k = offset[i]; k < offset[i + 1]; ++k) {
      if (only_empty && touching(k)) continue;
      const PairContactRecord* found = by_pair.find(grains.id[i], grains.id[partner[k]]);
      if (found == nullptr) continue;
      start_contact(k, as_seen_from(grains.id[i] <= grains.id[partner[k]], found->history));
    }
  }
}

}  // namespace crater
