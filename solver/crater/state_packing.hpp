// One list of a record's fields serves both directions (checkpoints' run states,
// impact_checkpoint.cpp and bed_checkpoint.cpp): Io is a Packer (const values) or an Unpacker
// (values to fill). Numbers go as their bytes, so every double comes back bit for bit.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "crater/parallel/byte_buffer.hpp"
#include "crater/parallel/grain_packing.hpp"
#include "crater/state/run_result.hpp"

namespace crater::state_packing {

template <class Io, class F>
void snapshot_fields(Io& io, F& f) {
  io(f.step), io(f.time), io(f.id), io(f.position), io(f.velocity), io(f.radius);
}

class Packer {
 public:
  template <class T>
  requires std::is_arithmetic_v<T>
  void operator()(const T& v) { w_.put(v); }
  void operator()(const Vec3& v) { put_vec(w_, v); }
  void operator()(const ParticleSnapshot& f) { snapshot_fields(*this, f); }
  void operator()(const std::string& s) {
    w_.put(static_cast<std::uint64_t>(s.size()));
    for (char c : s) w_.put(c);
  }
  template <class T>
  void operator()(const std::vector<T>& values) {
    w_.put(static_cast<std::uint64_t>(values.size()));
    for (const T& v : values) (*this)(v);
  }
  std::vector<char>& bytes() { return w_.bytes(); }

 private:
  ByteWriter w_;
};

class Unpacker {
 public:
  explicit Unpacker(const std::vector<char>& bytes) : r_(bytes), size_(bytes.size()) {}
  template <class T>
  requires std::is_arithmetic_v<T>
  void operator()(T& v) { v = r_.get<T>(); }
  void operator()(Vec3& v) { v = get_vec(r_); }
  void operator()(ParticleSnapshot& f) { snapshot_fields(*this, f); }
  void operator()(std::string& s) {
    s.resize(length());
    for (char& c : s) c = r_.get<char>();
  }
  template <class T>
  void operator()(std::vector<T>& values) {
    values.resize(length());
    for (T& v : values) (*this)(v);
  }
  bool done() const { return r_.done(); }

 private:
  std::size_t length() {
    const auto n = r_.get<std::uint64_t>();
    if (n > size_) throw std::runtime_error("a length beyond the record's end");
    return static_cast<std::size_t>(n);
  }
  ByteReader r_;
  std::size_t size_;
};

// The simulation's counters of a checkpoint (its quiescence counts travel per rank).
template <class Io, class C>
void counter_fields(Io& io, C& c) {
  io(c.time), io(c.step_count), io(c.rebuilds_since_sort), io(c.list_rebuilds);
  io(c.energy_reference), io(c.largest_overlap_ratio), io(c.migrations), io(c.x_cuts);
  io(c.z_cuts);
}

}  // namespace crater::state_packing
