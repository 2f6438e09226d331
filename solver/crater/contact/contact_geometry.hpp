// Where two bodies touch: the one description of a contact's geometry that every force loop
// (grain pairs, the projectile, the walls) builds and the contact law reads (the energy
// diagnostic uses the same sphere test and overlap). The sphere–sphere case is built here once, so
// the loops differ only in their bookkeeping (which pairs, which histories), as in LAMMPS' granular
// refactor.
#pragma once

#include <cmath>

#include "crater/contact/hertz_normal.hpp"
#include "crater/core/vec3.hpp"

namespace crater {

struct ContactGeometry {
  Vec3 normal;                   // unit vector from body j towards body i
  double overlap;                // δ_n > 0
  double r_c;                    // effective radius
  double m_c;                    // effective mass
  double lever_i;                // distance from i's centre to its surface along −n (its radius)
  double lever_j;                // same for j (0 for a wall)
  double rolling_inertia = 0.0;  // I_r, needed only by the EPSD rolling dashpot
  ContactSize size{};            // a = √(r_c δ_n) and √(a m_c) (contact_size)
};

// The geometry with its size, from the normal, overlap, r_c, m_c, levers and I_r.
inline ContactGeometry contact_geometry(const Vec3& normal, double overlap, double r_c, double m_c,
                                        double lever_i, double lever_j, double rolling_inertia) {
  return {normal,
          overlap,
          r_c,
          m_c,
          lever_i,
          lever_j,
          rolling_inertia,
          contact_size(overlap, r_c, m_c)};
}

// Two spheres i and j, d = x_i − x_j: the cheap test first (no square root for the pairs that
// do not touch, most of a neighbour list), the geometry only for those that do.
struct SpherePair {
  Vec3 d;
  double reach;    // r_i + r_j
  double dist_sq;  // |d|²
  bool touching() const { return dist_sq < reach * reach; }
  double overlap() const { return reach - std::sqrt(dist_sq); }  // δ_n, for a touching pair
};

inline SpherePair sphere_pair(const Vec3& x_i, double r_i, const Vec3& x_j, double r_j) {
  const Vec3 d = x_i - x_j;
  return {d, r_i + r_j, d.squaredNorm()};
}

// r_c = r_i r_j / (r_i + r_j) and m_c = m_i m_j / (m_i + m_j) (the grain pairs take them from
// the list build, which computes them once per pair with the same formula).
inline double effective_radius(double r_i, double r_j) { return r_i * r_j / (r_i + r_j); }
inline double effective_mass(double m_i, double m_j) { return m_i * m_j / (m_i + m_j); }

// The geometry of a touching pair. I_r is passed in: the pair loop computes it only when the
// law has a rolling dashpot (it costs a division per contact).
inline ContactGeometry sphere_contact_geometry(const SpherePair& s, double r_i, double r_j,
                                               double r_c, double m_c, double rolling_inertia) {
  const double dist = std::sqrt(s.dist_sq);
  return contact_geometry(s.d * (1.0 / dist), s.reach - dist, r_c, m_c, r_i, r_j, rolling_inertia);
}

}  // namespace crater
