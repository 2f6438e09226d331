#include "crater/neighbor/pair_record_index.hpp"

#include <algorithm>
#include <stdexcept>

namespace crater {

// Fibonacci hashing: the key's high product bits, spread over the table.
std::size_t PairRecordIndex::slot_of(std::uint64_t key) const {
  return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ULL) >> 32) & mask_;
}

PairRecordIndex::PairRecordIndex(const std::vector<PairContactRecord>& records)
    : records_(records) {
  if (records.size() >= (std::size_t{1} << 31)) throw std::length_error("too many contact records");
  std::size_t capacity = 16;
  while (capacity < 2 * records.size()) capacity *= 2;  // at most half full: short probes
  keys_.assign(capacity, 0);
  position_.assign(capacity, 0);
  mask_ = capacity - 1;
  for (std::size_t r = 0; r < records.size(); ++r) {
    const std::uint64_t key = pair_key(records[r].id_a, records[r].id_b);
    std::size_t s = slot_of(key);
    while (keys_[s] != 0 && keys_[s] != key) s = (s + 1) & mask_;
    if (keys_[s] == key) continue;  // a later duplicate: the first is kept
    keys_[s] = key;
    position_[s] = static_cast<std::uint32_t>(r);
  }
}

const PairContactRecord* PairRecordIndex::find(std::int64_t a, std::int64_t b) const {
  const std::uint64_t key = pair_key(a, b);
  for (std::size_t s = slot_of(key); keys_[s] != 0; s = (s + 1) & mask_) {
    if (keys_[s] == key) return &records_[position_[s]];
  }
  return nullptr;
}

}  // namespace crater
