// Bed preparation: a settled, trimmed bed has a random-packing φ, denser for a lower settling
// friction (the paper's way of setting φ), a flat surface at y = 0 and its contact histories.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "crater/admission/time_step.hpp"
#include "crater/bed_preparation.hpp"
#include "engine_test_support.hpp"

namespace crater {
namespace {

TEST(BedPreparation, LowerSettlingFrictionGivesADenserRandomPacking) {
  BedPreparationReport frictionless_report, frictional_report;
  const PreparedBed frictionless =
      prepare_bed(testing::small_bed_scene(0.0), nullptr, &frictionless_report);
  const PreparedBed frictional =
      prepare_bed(testing::small_bed_scene(0.5), nullptr, &frictional_report);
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

// The highest grain centre and top of a prepared bed in the preparation's frame (before the
// bed was shifted to put its surface at y = 0; the container's bottom was at y = 0 there).
struct Heights {
  double centre = -INFINITY, top = -INFINITY;
};
Heights highest_before_the_shift(const PreparedBed& bed) {
  Heights h;
  for (std::size_t i = 0; i < bed.grains.size(); ++i) {
    const double y = bed.grains.position[i].y() - bed.bottom_height;
    h.centre = std::max(h.centre, y);
    h.top = std::max(h.top, y + bed.grains.radius[i]);
  }
  return h;
}

// The trim rules on one pour (the same seed, so the same settled bed until the trim). The
// relaxation after the trim moves a resting bed's grains by about a Hertz overlap (µm, see the
// next test), so the planes are checked to 2 % of a mean diameter (50 µm).
TEST(BedPreparation, TrimRulesCutTheSamePourAtTheirPlanes) {
  const SceneConfig centres_scene = testing::small_bed_scene(0.3);
  SceneConfig whole_scene = centres_scene, deeper_scene = centres_scene;
  whole_scene.bed.trim_rule = TrimRule::kWholeGrains;
  deeper_scene.bed.trim_depth = 1.0;
  BedPreparationReport centres_report, whole_report, deeper_report;
  const PreparedBed centres = prepare_bed(centres_scene, nullptr, &centres_report);
  const PreparedBed whole = prepare_bed(whole_scene, nullptr, &whole_report);
  const PreparedBed deeper = prepare_bed(deeper_scene, nullptr, &deeper_report);
  double d_sum = 0.0, n = 0.0;
  for (const SizeClass& c : centres_scene.size_distribution) {
    d_sum += c.diameter * static_cast<double>(c.count);
    n += static_cast<double>(c.count);
  }
  const double d_mean = d_sum / n, tolerance = 0.02 * d_mean;
  // One pour: the lowest column top is the same; the deeper plane is one mean diameter below.
  EXPECT_DOUBLE_EQ(whole_report.trim_height, centres_report.trim_height);
  EXPECT_NEAR(centres_report.trim_height - deeper_report.trim_height, d_mean, 1e-12);
  EXPECT_GT(whole_report.trimmed_grains, centres_report.trimmed_grains);
  EXPECT_GT(deeper_report.trimmed_grains, centres_report.trimmed_grains);
  const Heights c = highest_before_the_shift(centres), w = highest_before_the_shift(whole),
                d = highest_before_the_shift(deeper);
  // Centres: none above the plane, but grains stand out of it by up to a radius.
  EXPECT_LT(c.centre, centres_report.trim_height + tolerance);
  EXPECT_GT(c.top, centres_report.trim_height + 0.5 * 0.0015 - tolerance);
  EXPECT_LT(d.centre, deeper_report.trim_height + tolerance);
  // Whole grains: nothing reaches above the plane.
  EXPECT_LT(w.top, whole_report.trim_height + tolerance);
  std::printf("trimmed: centres %lld, whole grains %lld, 1 d deeper %lld\n",
              static_cast<long long>(centres_report.trimmed_grains),
              static_cast<long long>(whole_report.trimmed_grains),
              static_cast<long long>(deeper_report.trimmed_grains));
}

// A bed settled at 0.1 × the moduli is brought to the true ones in stages and relaxed until calm:
// it must then be at rest at the true moduli. At rest, another relaxation moves grains by about
// the change of their Hertz overlaps (~1 µm here, 0.04 % of a diameter); a bed still popping
// from the stiffening moves by a good part of a diameter (one jump of the moduli and a fixed
// 0.01 s relaxation: paper_3x's surface then sank 0.5 mm = 0.17 d). Bound: 1 % of d_mean.
TEST(BedPreparation, BedSettledSofterIsAtRestAtTheTrueModuli) {
  SceneConfig scene = testing::small_bed_scene(0.3);
  scene.grain_material.youngs_modulus = 1e8;
  scene.bed.settling_stiffness_scale = 0.1;
  BedPreparationReport report;
  const PreparedBed bed = prepare_bed(scene, nullptr, &report);
  EXPECT_TRUE(report.settled);
  EXPECT_EQ(bed.grain_youngs_modulus, 1e8);
  const double dt = choose_time_step(scene, 1.0).time_step;
  const PreparedBed again = relaxed_with(scene, bed, dt);
  ASSERT_EQ(again.grains.size(), bed.grains.size());
  std::map<std::int64_t, Vec3> before;  // the simulation may reorder grains: match them by id
  for (std::size_t i = 0; i < bed.grains.size(); ++i)
    before[bed.grains.id[i]] = bed.grains.position[i];
  double moved = 0.0;
  for (std::size_t i = 0; i < again.grains.size(); ++i) {
    moved += (again.grains.position[i] - before.at(again.grains.id[i])).norm();
  }
  moved /= static_cast<double>(bed.grains.size());
  EXPECT_LT(moved, 0.01 * 0.0025) << "mean displacement " << moved << " m";
  EXPECT_GT(bed.packing_fraction, 0.53);
  EXPECT_LT(bed.packing_fraction, 0.67);
  std::printf("soft-settled bed: phi = %.4f, mean displacement in a further relaxation %.3g m\n",
              bed.packing_fraction, moved);
}

}  // namespace
}  // namespace crater
