// Small vector algebra: Eigen's fixed-size 3-vectors, fully inlined.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

namespace crater {
using Vec3 = Eigen::Vector3d;
}  // namespace crater
