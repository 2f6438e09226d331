// Spatial decomposition of the bed over ranks: a px × pz grid of columns in the horizontal
// x–z plane. The bed is a short wide cylinder, so vertical columns keep every rank's share of
// the bed's height (and of the impact's depth) and cut only the short horizontal faces; the
// outermost columns extend to infinity so every grain has exactly one owner. The cuts start
// uniform; with rebalancing on (with_rebalancing) DomainExchange shifts them by measured work.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "crater/core/vec3.hpp"

namespace crater {

class DomainDecomposition {
 public:
  // One rank owning everything.
  DomainDecomposition() : x_cuts_{-kInf, kInf}, z_cuts_{-kInf, kInf} {}

  // The most nearly square px × pz = ranks grid over the square [−half_width, half_width]².
  static DomainDecomposition grid(int ranks, int rank, double half_width) {
    DomainDecomposition d;
    int px = 1;
    for (int f = 1; f * f <= ranks; ++f) {
      if (ranks % f == 0) px = f;
    }
    d.px_ = px;
    d.pz_ = ranks / px;
    d.cx_ = rank % d.px_;
    d.cz_ = rank / d.px_;
    d.x_cuts_ = uniform_cuts(d.px_, half_width);
    d.z_cuts_ = uniform_cuts(d.pz_, half_width);
    return d;
  }

  // Cuts moved by work every `every_rebuilds` list builds when the ranks' work differs by more
  // than `threshold` (max/mean); 0: fixed cuts (column_balance.hpp).
  DomainDecomposition& with_rebalancing(int every_rebuilds, double threshold = 1.03) {
    rebalance_every_ = every_rebuilds;
    rebalance_threshold_ = threshold;
    return *this;
  }
  int rebalance_every() const { return rebalance_every_; }
  double rebalance_threshold() const { return rebalance_threshold_; }

  // Columns along x (axis 0) or z (axis 2), and the parts − 1 cuts between them.
  int parts(int axis) const { return axis == 0 ? px_ : pz_; }
  std::vector<double> interior_cuts(int axis) const {
    const std::vector<double>& c = axis == 0 ? x_cuts_ : z_cuts_;
    return std::vector<double>(c.begin() + 1, c.end() - 1);
  }
  void set_interior_cuts(int axis, const std::vector<double>& interior) {
    std::vector<double>& c = axis == 0 ? x_cuts_ : z_cuts_;
    std::copy(interior.begin(), interior.end(), c.begin() + 1);
  }

  int ranks() const { return px_ * pz_; }
  int px() const { return px_; }
  int pz() const { return pz_; }
  int rank() const { return cz_ * px_ + cx_; }

  bool owns(const Vec3& x) const { return owner_of(x) == rank(); }
  int owner_of(const Vec3& x) const {
    return column(z_cuts_, x.z()) * px_ + column(x_cuts_, x.x());
  }

  double lo_x() const { return x_cuts_[cx_]; }
  double hi_x() const { return x_cuts_[cx_ + 1]; }
  double lo_z() const { return z_cuts_[cz_]; }
  double hi_z() const { return z_cuts_[cz_ + 1]; }

  // Rank of the neighbouring column (dx, dz ∈ {−1, 0, 1}), or −1 beyond the grid.
  int neighbor(int dx, int dz) const {
    const int x = cx_ + dx, z = cz_ + dz;
    if (x < 0 || z < 0 || x >= px_ || z >= pz_) return -1;
    return z * px_ + x;
  }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  static std::vector<double> uniform_cuts(int parts, double half_width) {
    std::vector<double> cuts(static_cast<std::size_t>(parts) + 1);
    for (int k = 0; k <= parts; ++k) cuts[k] = -half_width + 2.0 * half_width * k / parts;
    cuts.front() = -kInf;
    cuts.back() = kInf;
    return cuts;
  }
  static int column(const std::vector<double>& cuts, double v) {
    int c = 0;
    while (c + 2 < static_cast<int>(cuts.size()) && v >= cuts[c + 1]) ++c;
    return c;
  }

  int px_ = 1, pz_ = 1, cx_ = 0, cz_ = 0;
  int rebalance_every_ = 0;
  double rebalance_threshold_ = 1.03;
  std::vector<double> x_cuts_, z_cuts_;
};

}  // namespace crater
