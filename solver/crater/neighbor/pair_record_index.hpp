// Contact records looked up by their pair of global ids, for handing histories over at a list
// rebuild (NeighborList::restore_contacts). On more than one rank every rebuild goes through
// records, and at 10⁶ grains there are ≈ 3 × 10⁶ of them: a node-based std::unordered_map spent
// most of its time allocating and chasing nodes. This is an open-addressing table (linear
// probing) over one flat array, built once per rebuild and only read afterwards.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "crater/state/prepared_bed.hpp"

namespace crater {

// Key of an unordered grain pair by global ids.
inline std::uint64_t pair_key(std::int64_t a, std::int64_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) ^ static_cast<std::uint64_t>(b);
}

class PairRecordIndex {
 public:
  // Indexes `records` (kept by reference: they must outlive the index). Of records with the same
  // pair the first is found, as an emplace into a map would keep it.
  explicit PairRecordIndex(const std::vector<PairContactRecord>& records);

  // The record of the unordered pair (a, b), or null.
  const PairContactRecord* find(std::int64_t a, std::int64_t b) const;

 private:
  std::size_t slot_of(std::uint64_t key) const;

  const std::vector<PairContactRecord>& records_;
  std::vector<std::uint64_t> keys_;      // pair_key; 0: empty (no pair has key 0: its ids differ)
  std::vector<std::uint32_t> position_;  // index into records_ of the slot's record
  std::size_t mask_ = 0;
};

}  // namespace crater
