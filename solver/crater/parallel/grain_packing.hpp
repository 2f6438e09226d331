// Byte layouts of a grain (everything it carries) and of a pair contact record, shared by
// migration between ranks and by gathering a bed or a snapshot on rank 0.
#pragma once

#include <cstdint>
#include <type_traits>

#include "crater/parallel/byte_buffer.hpp"
#include "crater/state/particles.hpp"
#include "crater/state/prepared_bed.hpp"

namespace crater {

inline void put_vec(ByteWriter& w, const Vec3& v) {
  w.put(v.x());
  w.put(v.y());
  w.put(v.z());
}
inline Vec3 get_vec(ByteReader& r) {
  const double x = r.get<double>(), y = r.get<double>(), z = r.get<double>();
  return Vec3(x, y, z);
}
inline void put_history(ByteWriter& w, const ContactHistory& h) {
  put_vec(w, h.shear);
  put_vec(w, h.rolling);
}
inline ContactHistory get_history(ByteReader& r) {
  ContactHistory h;
  h.shear = get_vec(r);
  h.rolling = get_vec(r);
  return h;
}

// One field value of a grain, in its byte layout.
template <class T>
void put_value(ByteWriter& w, const T& v) {
  if constexpr (std::is_same_v<T, Vec3>) {
    put_vec(w, v);
  } else if constexpr (std::is_same_v<T, ContactHistory>) {
    put_history(w, v);
  } else {
    w.put(v);
  }
}
template <class T>
void get_value(ByteReader& r, T& v) {
  if constexpr (std::is_same_v<T, Vec3>) {
    v = get_vec(r);
  } else if constexpr (std::is_same_v<T, ContactHistory>) {
    v = get_history(r);
  } else {
    v = r.get<T>();
  }
}

// Everything an owned grain carries (every field of particle_fields(), the quiescence state
// included), so that its new owner continues it exactly.
inline void pack_grain(ByteWriter& w, const Particles& g, std::size_t i) {
  for_each_particle_field([&](const auto& f) { put_value(w, (g.*f.member)[i]); });
}

inline void unpack_grain(ByteReader& r, Particles& g) {
  const std::size_t i = g.append_blank();
  for_each_particle_field([&](const auto& f) { get_value(r, (g.*f.member)[i]); });
}

inline void pack_record(ByteWriter& w, const PairContactRecord& rec) {
  w.put(rec.id_a);
  w.put(rec.id_b);
  put_history(w, rec.history);
}
inline PairContactRecord unpack_record(ByteReader& r) {
  PairContactRecord rec;
  rec.id_a = r.get<std::int64_t>();
  rec.id_b = r.get<std::int64_t>();
  rec.history = get_history(r);
  return rec;
}

}  // namespace crater
