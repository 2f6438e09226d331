// Verlet list of grain pairs closer than r_i + r_j + skin (a half list: each pair once), built
// from a cell grid or, for testing, by brute force. Each entry carries its contact history,
// which is handed over by the grains' global ids when the list is rebuilt, so it survives
// rebuilds, re-sorting of the grains and their migration between domains.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "crater/contact/contact_geometry.hpp"
#include "crater/contact/contact_history.hpp"
#include "crater/core/memory_footprint.hpp"
#include "crater/neighbor/cell_grid.hpp"
#include "crater/neighbor/motion_gauge.hpp"
#include "crater/state/particles.hpp"
#include "crater/state/prepared_bed.hpp"

namespace crater {

enum class PairSearch { kCellList, kBruteForce };

class NeighborList {
 public:
  explicit NeighborList(double skin = 0.0, PairSearch search = PairSearch::kCellList)
      : skin_(skin), search_(search) {}

  double skin() const { return skin_; }

  // Rebuilds the pairs of the owned grains (with each other and with ghosts). Histories are
  // carried over row by row when the owned grains kept their order; after a reordering they
  // must be handed over as records (keyed by global ids) taken before the grains moved.
  void rebuild(const Particles& grains,
               const std::vector<PairContactRecord>* handed_over = nullptr);
  // Rebuilds after any reordering of the grains (a spatial sort, grains migrating in or out),
  // carrying every history the last list holds over by the pairs' global ids: a pair found in
  // the row of either of its grains (its history flipped when it changed rows) keeps it, as if
  // handed over as a record, without building one per contact. Pairs the last list did not
  // hold (grains that arrived) take theirs from `arrived` (the records migration brought).
  void rebuild_carrying(const Particles& grains, const std::vector<PairContactRecord>& arrived);

  // Grains that get a thicker skin, `hot_skin`, at the next builds (one flag per entry, owned
  // grains and ghosts, in storage order; set before each build). A pair's reach is
  // r_i + r_j + (s_i + s_j)/2, so it cannot touch unlisted while each grain has moved less than
  // half its own skin. Fast grains given a thick skin make the list last longer where one fast
  // grain would otherwise rebuild the whole list (hot_grains.hpp chooses them). Empty flags:
  // every grain has the list's skin, and the list is the plain Verlet list.
  void set_hot_grains(std::vector<std::uint8_t> hot, double hot_skin);
  double skin_of(std::size_t i) const { return i < hot_.size() && hot_[i] ? hot_skin_ : skin_; }

  // How far the owned grains moved since the last build: the largest displacement, and whether
  // a grain moved more than half its own skin (then a pair the list lacks may touch). The gauge
  // does the same one grain at a time, inside another sweep over the owned grains.
  using Motion = ListMotion;
  Motion motion_since_build(const Particles& grains) const;
  MotionGauge motion_gauge(std::size_t owned) const {
    return MotionGauge(reference_position_, hot_, skin_, hot_skin_, owned);
  }

  // Histories of touching pairs, keyed by global ids (for saving a bed or migrating grains).
  std::vector<PairContactRecord> active_contacts(const Particles& grains) const;
  // The same, only of the pairs with an owned grain flagged in `leaving` (one per owned grain):
  // what migration must carry, in active_contacts' order.
  std::vector<PairContactRecord> active_contacts_of(const Particles& grains,
                                                    const std::vector<std::uint8_t>& leaving) const;
  // Puts saved histories onto the matching pairs of the current list.
  void restore_contacts(const Particles& grains, const std::vector<PairContactRecord>& records);

  // Pair storage (compressed rows): partners of grain i are partner[offset[i] .. offset[i+1]).
  std::vector<std::size_t> offset;
  std::vector<std::uint32_t> partner;

  // A pair's contact history (its tangential and rolling springs) is held only while it touches:
  // spring_of[k] indexes `springs`, or is kNoSpring. About 2 of a grain's 3.6 listed pairs touch
  // in a bed, and the force loop streams the springs every step: 48 B for each listed pair had
  // been most of its memory traffic (issue 29; docs/performance.md, "Two traffic cuts"). Each
  // build lays the springs out in row order; a contact that starts between builds takes the slot
  // of one that ended.
  static constexpr std::uint32_t kNoSpring = UINT32_MAX;
  std::vector<std::uint32_t> spring_of;
  std::vector<ContactHistory> springs;
  bool touching(std::size_t k) const { return spring_of[k] != kNoSpring; }  // at the last forces
  ContactHistory& history(std::size_t k) { return springs[spring_of[k]]; }  // touching(k) only
  const ContactHistory& history(std::size_t k) const { return springs[spring_of[k]]; }
  ContactHistory history_or_none(std::size_t k) const {
    return touching(k) ? history(k) : ContactHistory{};
  }
  // Pair k touches from now on, with springs h (or keeps touching, its springs set to h).
  void start_contact(std::size_t k, ContactHistory h = {}) {
    if (touching(k)) {
      history(k) = h;
      return;
    }
    if (free_springs_.empty()) {
      spring_of[k] = static_cast<std::uint32_t>(springs.size());
      springs.push_back(h);
    } else {
      spring_of[k] = free_springs_.back();
      free_springs_.pop_back();
      springs[spring_of[k]] = h;
    }
  }
  // Pair k parted: its springs are released.
  void end_contact(std::size_t k) {
    free_springs_.push_back(spring_of[k]);
    spring_of[k] = kNoSpring;
  }
  void end_all_contacts();

  std::size_t pair_count() const { return partner.size(); }
  // Bytes of the pairs' own arrays (partner, spring index, springs), and of the
  // bookkeeping around them (row offsets, the build's positions and ids, the id map, the grid).
  MemoryFootprint pair_footprint() const {
    return MemoryFootprint{}.add(partner).add(spring_of).add(springs).add(free_springs_);
  }
  MemoryFootprint bookkeeping_footprint() const {
    return MemoryFootprint{}
        .add(offset)
        .add(reference_position_)
        .add(built_ids_)
        .add(old_row_of_id_)
        .add(hot_)
        .add(grid_.footprint());
  }

 private:
  void build_cell_list(const Particles& grains);
  // The pairs a hot grain reaches beyond the plain reach r_i + r_j + skin, as (row, partner).
  std::vector<std::pair<std::uint32_t, std::uint32_t>> hot_pairs(const Particles& grains) const;
  void build_brute_force(const Particles& grains);
  void carry_over_histories(const NeighborList& old, const std::vector<std::int64_t>& old_ids,
                            const Particles& grains);
  void carry_over_by_ids(const NeighborList& old, const std::vector<std::int64_t>& old_ids,
                         std::size_t old_owned, const Particles& grains);
  void fill_from_records(const Particles& grains, const std::vector<PairContactRecord>& records);
  void apply_records(const Particles& grains, const std::vector<PairContactRecord>& records,
                     bool only_empty);
  // Records of the touching pairs (row i, partner j) for which keep(i, j) holds, in row order.
  template <class Keep>
  std::vector<PairContactRecord> contacts_where(const Particles& grains, Keep&& keep) const {
    std::vector<PairContactRecord> records;
    if (offset.size() != grains.owned() + 1) return records;
    for (std::size_t i = 0; i < grains.owned(); ++i) {
      for (std::size_t k = offset[i]; k < offset[i + 1]; ++k) {
        if (!touching(k)) continue;
        if (!keep(i, partner[k])) continue;
        const std::int64_t a = grains.id[i], b = grains.id[partner[k]];
        records.push_back({std::min(a, b), std::max(a, b), history_seen_from_smaller_id(a, b, k)});
      }
    }
    return records;
  }
  ContactHistory history_seen_from_smaller_id(std::int64_t a, std::int64_t b, std::size_t k) const;
  void swap_pairs_into(NeighborList& old);
  void build_pairs(const Particles& grains);
  void start_partners(std::size_t rows);
  void remember_build(const Particles& grains);
  bool same_owned_order(const Particles& grains) const;

  double skin_;
  PairSearch search_;
  // set_hot_grains: the entries with the thick skin, kept until the next build's call (the owned
  // grains keep their rows between builds, so their flags still say which skin they have).
  std::vector<std::uint8_t> hot_;
  double hot_skin_ = 0.0;
  CellGrid grid_;
  std::vector<Vec3> reference_position_;
  std::vector<std::int64_t> built_ids_;  // ids of owned grains and ghosts at the last build
  std::size_t built_owned_ = 0;
  std::vector<std::int64_t> old_row_of_id_;  // carry_over_by_ids' map, kept between builds
  std::size_t last_pair_count_ = 0;
  std::vector<std::uint32_t> free_springs_;  // slots of `springs` whose contact ended
};

}  // namespace crater
