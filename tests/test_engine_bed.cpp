// Bed preparation: a settled, trimmed bed has a random-packing φ, denser for a lower settling
// friction (the paper's way of setting φ), a flat surface at y = 0 and its contact histories.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "crater/bed_preparation.hpp"
#include "engine_test_support.hpp"

namespace crater {
namespace {

TEST(BedPreparation, LowerSettlingFrictionGivesADenserRandomPacking) {
  BedPreparationReport frictionless_report, frictional_report;
  const PreparedBed frictionless = prepare_bed(testing::small_bed_scene(0.0), nullptr, &frictionless_report);
  const PreparedBed frictional = prepare_bed(testing::small_bed_scene(0.5), nullptr, &frictional_report);
  EXPECT_TRUE(frictionless_report.settled);
  EXPECT_TRUE(frictional_report.settled);
  // Random packings of spheres lie between random-loose (≈0.55) and random-close (≈0.64,
  // a little more for polydisperse grains) packing.
  for (const PreparedBed* bed : {&frictionless, &frictional}) {
    EXPECT_GT(bed->packing_fraction, 0.53);
    EXPECT_LT(bed->packing_fraction, 0.67);
  }
  EXPECT_GT(frictionless.packing_fraction, frictional.packing_fraction + 0.01);
  std::printf("phi(settling mu = 0) = %.4f, phi(settling mu = 0.5) = %.4f\n",
              frictionless.packing_fraction, frictional.packing_fraction);
}

TEST(BedPreparation, TrimmedBedIsFlatAtZeroAndKeepsItsContacts) {
  BedPreparationReport report;
  const PreparedBed bed = prepare_bed(testing::small_bed_scene(0.3), nullptr, &report);
  EXPECT_GT(report.trimmed_grains, 0);
  EXPECT_EQ(bed.inserted_grains, 2200);
  EXPECT_EQ(static_cast<std::int64_t>(bed.grains.size()), 2200 - report.trimmed_grains);
  // No grain top stands more than a large grain above the surface (it was trimmed flat).
  for (std::size_t i = 0; i < bed.grains.size(); ++i) {
    ASSERT_LT(bed.grains.position[i].y() + bed.grains.radius[i], 0.0035 + 0.002);
  }
  EXPECT_LT(bed.bottom_height, -0.01);
  // A resting bed has about half its grains' coordination as active contacts (z ≈ 4–6 each).
  EXPECT_GT(bed.contacts.size(), bed.grains.size());
  EXPECT_LT(bed.contacts.size(), 4 * bed.grains.size());
}

}  // namespace
}  // namespace crater
