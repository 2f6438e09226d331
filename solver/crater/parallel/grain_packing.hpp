// Byte layouts of a grain (everything it carries) and of a pair contact record, shared by
// migration between ranks and by gathering a bed or a snapshot on rank 0.
#pragma once

#include <cstdint>

#include "crater/parallel/byte_buffer.hpp"
#include "crater/particles.hpp"
#include "crater/prepared_bed.hpp"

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

// Everything an owned grain carries, so that its new owner continues it exactly.
inline void pack_grain(ByteWriter& w, const Particles& g, std::size_t i) {
  w.put(g.id[i]);
  for (const Vec3* v : {&g.position[i], &g.velocity[i], &g.angular_velocity[i], &g.force[i], &g.torque[i]}) {
    put_vec(w, *v);
  }
  for (double s : {g.radius[i], g.mass[i], g.inverse_mass[i], g.inverse_inertia[i]}) w.put(s);
  put_history(w, g.bottom_history[i]);
  put_history(w, g.side_history[i]);
  put_history(w, g.projectile_history[i]);
}

inline void unpack_grain(ByteReader& r, Particles& g) {
  const auto id = r.get<std::int64_t>();
  const Vec3 x = get_vec(r), v = get_vec(r), w = get_vec(r), f = get_vec(r), t = get_vec(r);
  const double radius = r.get<double>(), mass = r.get<double>();
  const double inverse_mass = r.get<double>(), inverse_inertia = r.get<double>();
  g.add(id, x, radius, 1.0);
  g.velocity.back() = v;
  g.angular_velocity.back() = w;
  g.force.back() = f;
  g.torque.back() = t;
  g.mass.back() = mass;
  g.inverse_mass.back() = inverse_mass;
  g.inverse_inertia.back() = inverse_inertia;
  g.bottom_history.back() = get_history(r);
  g.side_history.back() = get_history(r);
  g.projectile_history.back() = get_history(r);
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
