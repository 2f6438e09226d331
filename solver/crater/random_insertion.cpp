#include "crater/random_insertion.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <vector>

namespace crater {

namespace {

double largest_diameter(const SceneConfig& s) { return size_range(s.size_distribution).d_max; }

// Hash grid of already placed grains for overlap tests.
class PlacementGrid {
 public:
  explicit PlacementGrid(double cell) : cell_(cell) {}
  bool overlaps(const Vec3& x, double r, const Particles& placed) const {
    const auto c = cell(x);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(key(c[0] + dx, c[1] + dy, c[2] + dz));
          if (it == cells_.end()) continue;
          for (std::size_t j : it->second) {
            const double reach = r + placed.radius[j];
            if ((x - placed.position[j]).squaredNorm() < reach * reach) return true;
          }
        }
    return false;
  }
  void add(const Vec3& x, std::size_t index) {
    const auto c = cell(x);
    cells_[key(c[0], c[1], c[2])].push_back(index);
  }

 private:
  std::array<std::int64_t, 3> cell(const Vec3& x) const {
    return {static_cast<std::int64_t>(std::floor(x.x() / cell_)),
            static_cast<std::int64_t>(std::floor(x.y() / cell_)),
            static_cast<std::int64_t>(std::floor(x.z() / cell_))};
  }
  static std::int64_t key(std::int64_t a, std::int64_t b, std::int64_t c) {
    return ((a + 1048576) << 42) ^ ((b + 1048576) << 21) ^ (c + 1048576);
  }
  double cell_;
  std::unordered_map<std::int64_t, std::vector<std::size_t>> cells_;
};

}  // namespace

double insertion_height(const SceneConfig& s) {
  double solid = 0.0;
  for (const auto& c : s.size_distribution) {
    solid += static_cast<double>(c.count) * M_PI * c.diameter * c.diameter * c.diameter / 6.0;
  }
  const double usable_radius = 0.5 * insertion_column_diameter(s) - 0.5 * largest_diameter(s);
  return solid / (s.bed.insertion_packing_fraction * M_PI * usable_radius * usable_radius);
}

Particles insert_random_grains(const SceneConfig& s) {
  std::vector<SizeClass> classes = s.size_distribution;
  std::sort(classes.begin(), classes.end(),
            [](const SizeClass& a, const SizeClass& b) { return a.diameter > b.diameter; });
  const double d_max = largest_diameter(s);
  // The central column (bed.insertion_diameter), the whole container by default.
  const double radius = 0.5 * insertion_column_diameter(s);
  double height = insertion_height(s) + d_max;
  std::mt19937_64 rng(s.bed.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Particles grains;
  PlacementGrid grid(d_max);
  constexpr int kAttemptsPerGrain = 2000;
  for (const auto& c : classes) {
    const double r = 0.5 * c.diameter;
    const double reach = radius - r;
    for (std::int64_t n = 0; n < c.count; ++n) {
      int attempts = 0;
      Vec3 x;
      do {
        if (++attempts > kAttemptsPerGrain) {
          height *= 1.05;  // too crowded: let the column grow a little
          attempts = 0;
        }
        const double rho = reach * std::sqrt(unit(rng)), angle = 2.0 * M_PI * unit(rng);
        x = Vec3(rho * std::cos(angle), r + (height - 2.0 * r) * unit(rng), rho * std::sin(angle));
      } while (grid.overlaps(x, r, grains));
      if (x.y() + r > s.container.height) {
        std::ostringstream msg;
        msg << "container.height: " << s.container.height
            << " m is too low to insert the grains at "
            << "bed.insertion_packing_fraction " << s.bed.insertion_packing_fraction
            << " (needs about " << height << " m)";
        throw std::runtime_error(msg.str());
      }
      grid.add(x, grains.size());
      grains.add(static_cast<std::int64_t>(grains.size()), x, r, s.grain_material.density);
    }
  }
  return grains;
}

}  // namespace crater
