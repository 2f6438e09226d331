// projectile.impact_point in the spec: read, validated against the container and the expected
// crater, and kept out of the prepared bed's identity (points on one bed share it).
#include <gtest/gtest.h>

#include <string>

#include "crater/admission/scene_validation.hpp"
#include "crater/model/auto_sizing.hpp"
#include "crater/run_plan.hpp"
#include "crater/spec/spec_adapter.hpp"

namespace crater {
namespace {

// Default container (0.125 m) and sand; a 15 mm steel sphere from 0.1 m: Uehara's D_c ≈ 40 mm.
std::string SpecAt(const std::string& impact_point) {
  return R"({"materials": {"projectile": {"youngs_modulus": 2e10, "poisson_ratio": 0.3, "density": 7865}},
             "size_distribution": [{"diameter": 0.002, "count": 100}],
             "projectile": {"diameter": 0.015, "drop_height": 0.1, "impact_point": )" +
         impact_point + "}}";
}

std::string Refusal(const std::string& json, std::string* field = nullptr) {
  try {
    resolve(scene_from_json(json));  // the impact point is checked against the scene as run
  } catch (const SpecError& error) {
    if (field) *field = error.field();
    return error.what();
  }
  return "<accepted>";
}

TEST(ImpactPoint, DefaultsToTheAxisAndIsRead) {
  const SceneConfig centre = scene_from_json(SpecAt("{}"));
  EXPECT_EQ(centre.projectile.impact_x, 0.0);
  EXPECT_EQ(centre.projectile.impact_z, 0.0);
  const SceneConfig off = scene_from_json(SpecAt(R"({"x": 0.006, "z": -0.004})"));
  EXPECT_EQ(off.projectile.impact_x, 0.006);
  EXPECT_EQ(off.projectile.impact_z, -0.004);
}

TEST(ImpactPoint, IsNotPartOfTheBed) {
  const SceneConfig centre = scene_from_json(SpecAt("{}"));
  const SceneConfig off = scene_from_json(SpecAt(R"({"x": 0.006, "z": 0.01})"));
  EXPECT_EQ(bed_spec_hash(centre), bed_spec_hash(off));
  EXPECT_EQ(bed_spec_key(off).find("impact"), std::string::npos) << bed_spec_key(off);
}

TEST(ImpactPoint, OutsideTheContainerIsRefusedNamingTheAxis) {
  std::string field;
  const std::string message = Refusal(SpecAt(R"({"x": 0.06})"), &field);
  EXPECT_EQ(field, "projectile.impact_point.x") << message;
  EXPECT_NE(message.find("(-0.055, 0.055) m"), std::string::npos) << message;
  Refusal(SpecAt(R"({"z": -0.07})"), &field);
  EXPECT_EQ(field, "projectile.impact_point.z");
}

TEST(ImpactPoint, ACraterReachingTheWallIsRefusedWithTheAllowedOffset) {
  const SceneConfig centre = scene_from_json(SpecAt("{}"));
  const double crater = advise_container(centre).crater.diameter_uehara;
  const double allowed = 0.0625 - 0.5 * crater;
  ASSERT_GT(allowed, 0.03);  // the numbers below assume D_c ≈ 40 mm
  ASSERT_LT(allowed, 0.05);
  EXPECT_EQ(Refusal(SpecAt(R"({"x": 0.03})")), "<accepted>");
  // 0.04 along each axis is 0.0566 m from the axis: inside the container, its crater not.
  std::string field;
  const std::string message = Refusal(SpecAt(R"({"x": 0.04, "z": 0.04})"), &field);
  EXPECT_EQ(field, "projectile.impact_point") << message;
  EXPECT_NE(message.find("must lie at most " + format_spec_number(allowed) + " m"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("got |(x, z)| = "), std::string::npos) << message;
}

}  // namespace
}  // namespace crater
