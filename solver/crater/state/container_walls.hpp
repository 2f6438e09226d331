// The steel container: a flat bottom (a plane y = bottom) and a vertical cylinder of radius R
// about the y axis. An optional lid (a plane y = lid, normal −y) closes it for closed-box tests.
// Each returns the contact geometry of a grain with that wall, if they overlap.
#pragma once

#include <cmath>
#include <optional>

#include "crater/contact/contact_law.hpp"
#include "crater/core/vec3.hpp"

namespace crater {

struct ContainerWalls {
  double bottom = 0.0;        // y of the bottom plane
  double radius = 0.0;        // inner radius of the side wall
  std::optional<double> lid;  // y of the lid, if closed

  // Walls have infinite mass and radius: r_c = r_i, m_c = m_i, lever_j = 0, I_r = 1.4 m r².
  static ContactGeometry wall_geometry(const Vec3& normal, double overlap, double r, double m) {
    return contact_geometry(normal, overlap, r, m, r, 0.0, 1.4 * m * r * r);
  }

  std::optional<ContactGeometry> bottom_contact(const Vec3& x, double r, double m) const {
    const double overlap = r - (x.y() - bottom);
    if (overlap <= 0.0) return std::nullopt;
    return wall_geometry(Vec3::UnitY(), overlap, r, m);
  }

  std::optional<ContactGeometry> lid_contact(const Vec3& x, double r, double m) const {
    if (!lid) return std::nullopt;
    const double overlap = r - (*lid - x.y());
    if (overlap <= 0.0) return std::nullopt;
    return wall_geometry(-Vec3::UnitY(), overlap, r, m);
  }

  std::optional<ContactGeometry> side_contact(const Vec3& x, double r, double m) const {
    const double axial_sq = x.x() * x.x() + x.z() * x.z();
    const double reach = radius - r;  // grains whose centre is inside this radius cannot touch
    if (axial_sq <= reach * reach) return std::nullopt;
    const double axial = std::sqrt(axial_sq);
    const double overlap = r - (radius - axial);
    // The normal points from the wall towards the axis, i.e. into the grain.
    const Vec3 normal = axial > 0.0 ? Vec3(-x.x() / axial, 0.0, -x.z() / axial) : Vec3::UnitX();
    return wall_geometry(normal, overlap, r, m);
  }
};

}  // namespace crater
