// Bytes an array holds: `used` by its entries, `allocated` by its capacity. Both are reported
// because a grown std::vector keeps up to twice its size allocated (untouched pages of it need
// not be resident, so the process's peak memory can lie between the two).
#pragma once

#include <cstddef>
#include <vector>

namespace crater {

struct MemoryFootprint {
  std::size_t used = 0;
  std::size_t allocated = 0;

  template <class T>
  MemoryFootprint& add(const std::vector<T>& v) {
    used += v.size() * sizeof(T);
    allocated += v.capacity() * sizeof(T);
    return *this;
  }
  MemoryFootprint& add(const MemoryFootprint& other) {
    used += other.used;
    allocated += other.allocated;
    return *this;
  }
};

}  // namespace crater
