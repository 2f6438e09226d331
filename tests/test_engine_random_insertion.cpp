// Random insertion: the cloud fills the container, or only the central column of
// bed.insertion_diameter (the pour of the angle-of-repose scene), without overlaps.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "crater/random_insertion.hpp"
#include "engine_test_support.hpp"

namespace crater {
namespace {

double largest_axis_distance(const Particles& g) {
  double reach = 0.0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    reach = std::max(reach, std::hypot(g.position[i].x(), g.position[i].z()) + g.radius[i]);
  }
  return reach;
}

TEST(RandomInsertion, GrainsLieInsideTheInsertionColumn) {
  SceneConfig s = testing::small_bed_scene(0.52);
  s.container = {0.2, 0.5};
  s.bed.insertion_diameter = 0.03;
  const Particles g = insert_random_grains(s);
  ASSERT_EQ(g.size(), 2200u);
  EXPECT_LE(largest_axis_distance(g), 0.015 + 1e-12);
  // The column is filled, not a thin core of it: some grain reaches its last large grain.
  EXPECT_GT(largest_axis_distance(g), 0.015 - 0.0035);
  for (std::size_t i = 0; i < g.size(); ++i) {
    ASSERT_GE(g.position[i].y() - g.radius[i], 0.0);
    for (std::size_t j = 0; j < i; ++j) {
      ASSERT_GE((g.position[i] - g.position[j]).norm(), g.radius[i] + g.radius[j]) << i << " " << j;
    }
  }
}

// The same cloud in a column of a quarter of the width stands about 16 times higher (the usable
// radius is the column's minus the largest grain's radius).
TEST(RandomInsertion, NarrowColumnStandsTallerForTheSameCloud) {
  SceneConfig s = testing::small_bed_scene(0.52);
  s.container = {0.12, 0.5};
  const double full = insertion_height(s);
  s.bed.insertion_diameter = 0.03;
  const double narrow = insertion_height(s);
  const double usable_full = 0.06 - 0.00175, usable_narrow = 0.015 - 0.00175;
  EXPECT_NEAR(narrow / full, std::pow(usable_full / usable_narrow, 2), 1e-9);
}

TEST(RandomInsertion, ZeroInsertionDiameterFillsTheContainer) {
  SceneConfig s = testing::small_bed_scene(0.52);
  const Particles g = insert_random_grains(s);
  EXPECT_LE(largest_axis_distance(g), 0.0225 + 1e-12);
  EXPECT_GT(largest_axis_distance(g), 0.0225 - 0.0035);
}

}  // namespace
}  // namespace crater
