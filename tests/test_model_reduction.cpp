// Model reductions applied to a spec (issue 6): the crater correlations that size a container,
// the warning for a container too small for its impact, auto-sizing, the stiffness scale, and
// the choice of a model from the measured catalogue by an error bound.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "crater/admission/scene_validation.hpp"
#include "crater/admission/time_step.hpp"
#include "crater/model/auto_sizing.hpp"
#include "crater/model/model_catalogue.hpp"
#include "crater/model/scaling/expected_crater.hpp"
#include "crater/run_plan.hpp"
#include "crater/spec/spec_adapter.hpp"

namespace crater {
namespace {

// The worked values of PHYSICS.md (μ_rep = 0.52, ρ_p = 7865, ρ = 2600, D_p = 15 mm) are printed
// to 0.1 mm, so they are matched to half of that plus the rounding of H they were made with.
constexpr double kTableTolerance = 0.06e-3;

ImpactCorrelationInput paper_impact(double drop_height) {
  ImpactCorrelationInput in;
  in.projectile_diameter = 0.015;
  in.projectile_density = 7865;
  in.grain_density = 2600;
  in.repose_friction = 0.52;
  in.drop_height = drop_height;
  in.impact_speed = std::sqrt(2.0 * 9.81 * drop_height);
  return in;
}

TEST(CraterCorrelations, ReproducePhysicsWorkedValues) {
  struct Row {
    double h, dc_uehara, depth_uehara, depth_katsuragi;
  };
  for (const Row& row : {Row{0.01, 26.8e-3, 7.9e-3, 11.0e-3}, Row{0.1, 41.4e-3, 14.0e-3, 19.1e-3},
                         Row{1.0, 71.1e-3, 28.8e-3, 33.0e-3}}) {
    const ExpectedCrater c = expected_crater(paper_impact(row.h));
    EXPECT_NEAR(c.depth_katsuragi, row.depth_katsuragi, kTableTolerance) << "h = " << row.h;
    EXPECT_NEAR(c.depth_uehara, row.depth_uehara, kTableTolerance) << "h = " << row.h;
    EXPECT_NEAR(c.diameter_uehara, row.dc_uehara, kTableTolerance) << "h = " << row.h;
  }
}

// A bed of ~2 mm grains under a 15 mm sphere dropped from 10 cm, in a container of the given
// diameter holding `count` grains.
std::string scene_json(double container, int count, const std::string& model) {
  return R"({"materials": {"grain": {"youngs_modulus": 1e8},
                           "projectile": {"youngs_modulus": 2e10, "poisson_ratio": 0.3, "density": 7865}},
             "size_distribution": [{"diameter": 0.002, "count": )" +
         std::to_string(count) + R"(}],
             "container": {"diameter": )" +
         std::to_string(container) + R"(, "height": 0.3},
             "projectile": {"diameter": 0.015, "drop_height": 0.1})" +
         (model.empty() ? "" : ", \"model\": " + model) + "}";
}

bool mentions(const std::vector<std::string>& warnings, const std::string& text) {
  for (const auto& w : warnings) {
    if (w.find(text) != std::string::npos) return true;
  }
  return false;
}

// What the engine runs of a spec: the reductions are resolve()'s.
RunPlan resolved(const std::string& json) { return resolve(scene_from_json(json)); }

TEST(AutoSize, WarnsWhenTheContainerIsNarrowerThanTheCrater) {
  // D_c (Uehara) is 41.4 mm at h = 0.1 m: 1.5 × D_c = 62 mm is the default advice.
  const RunPlan narrow = resolved(scene_json(0.05, 30000, ""));
  EXPECT_TRUE(mentions(narrow.warnings, "container.diameter")) << "a 50 mm container";
  EXPECT_NEAR(narrow.model.recommended_container_diameter, 1.5 * 41.4e-3, 0.1e-3);
  const RunPlan wide = resolved(scene_json(0.09, 60000, ""));
  EXPECT_FALSE(mentions(wide.warnings, "container.diameter")) << "a 90 mm container";
}

TEST(AutoSize, WarnsWhenTheBedIsShallowerThanTheExpectedDepth) {
  // 20000 grains of 2 mm fill a 90 mm container to ~17 mm at φ = 0.6: less than δ_Katsuragi
  // (19.1 mm) + 1 D_p.
  const SceneConfig shallow = scene_from_json(scene_json(0.09, 20000, ""));
  EXPECT_NEAR(estimated_bed_depth(shallow),
              20000 * std::pow(0.002, 3) / 6 / 0.6 / std::pow(0.045, 2) * 1.0, 1e-9);
  EXPECT_TRUE(mentions(resolved(scene_json(0.09, 20000, "")).warnings, "deep"));
  EXPECT_FALSE(mentions(resolved(scene_json(0.09, 80000, "")).warnings, "deep"));
}

TEST(AutoSize, ResizesContainerAndScalesCountsToTheAdvice) {
  const RunPlan plan = resolved(scene_json(0.12, 90000, R"({"auto_size": {"enabled": true}})"));
  const SceneConfig& sized = plan.scene;
  EXPECT_NEAR(sized.container.diameter, plan.model.recommended_container_diameter, 1e-12);
  EXPECT_NEAR(estimated_bed_depth(sized), plan.model.recommended_bed_depth,
              1e-3 * plan.model.recommended_bed_depth);
  // The time step's warnings come first; the reductions' would name the container or the depth.
  EXPECT_FALSE(mentions(plan.warnings, "container.diameter")) << "a sized container is wide enough";
  EXPECT_FALSE(mentions(plan.warnings, "deep")) << "and deep enough";
  EXPECT_LT(sized.size_distribution[0].count, 90000);
  EXPECT_EQ(scene_from_json(scene_json(0.12, 90000, R"({"auto_size": {"enabled": true}})"))
                .size_distribution[0]
                .count,
            90000)
      << "the scene read from the spec is what the user asked for";
}

// Found by the spec fuzzer (issue 32): a tiny but positive grain density, projectile density,
// diameter or gravity put the Katsuragi-Durian depth outside the Lambert W's domain, and the
// std::domain_error escaped admission (craterd answered INTERNAL). Now the scene is judged by
// its own checks, or refused naming auto-sizing when it asked for it; never a bare exception.
TEST(AutoSize, ASceneOutsideTheCorrelationsIsRefusedOrJudgedNotThrown) {
  std::string tiny_density = scene_json(0.09, 60000, "");
  tiny_density.replace(tiny_density.find(R"("density": 7865)"), 15, R"("density": 1e-300)");
  for (const std::string& model :
       {std::string(), std::string(R"({"auto_size": {"enabled": true}})")}) {
    std::string spec = tiny_density;
    if (!model.empty()) spec.insert(spec.size() - 1, ", \"model\": " + model);
    try {
      resolved(spec);
    } catch (const SpecError& e) {
      EXPECT_FALSE(e.field().empty()) << e.what();
      if (!model.empty()) {
        EXPECT_EQ(e.field(), "model.auto_size.enabled") << e.what();
      }
    }  // anything else escapes and fails the test
  }
}

TEST(ModelReduction, StiffnessScaleMultipliesGrainAndProjectileModuli) {
  const RunPlan plan = resolved(scene_json(0.09, 60000, R"({"stiffness_scale": 0.1})"));
  const SceneConfig& s = plan.scene;
  EXPECT_DOUBLE_EQ(plan.model.stiffness_scale, 0.1);
  EXPECT_DOUBLE_EQ(plan.model.grain_youngs_modulus, 1e7);
  EXPECT_DOUBLE_EQ(s.grain_material.youngs_modulus, 1e7);
  EXPECT_DOUBLE_EQ(s.projectile.material.youngs_modulus, 2e9);
  EXPECT_DOUBLE_EQ(s.wall_material.youngs_modulus, 2e11) << "the steel wall is not scaled";
}

TEST(ModelReduction, RefusesOutOfRangeKnobsNamingTheField) {
  auto refused = [](const std::string& model) {
    try {
      resolved(scene_json(0.09, 60000, model));
    } catch (const SpecError& e) {
      return e.field();
    }
    return std::string("<accepted>");
  };
  EXPECT_EQ(refused(R"({"stiffness_scale": 0})"), "model.stiffness_scale");
  EXPECT_EQ(refused(R"({"stiffness_scale": 2})"), "model.stiffness_scale");
  EXPECT_EQ(refused(R"({"quiescence": {"enabled": true, "speed_fraction": 0.5}})"),
            "model.quiescence.speed_fraction");
  EXPECT_EQ(refused(R"({"quiescence": {"quiet_steps": 1}})"), "model.quiescence.quiet_steps");
  EXPECT_EQ(refused(R"({"auto_size": {"diameter_margin": 1.0}})"),
            "model.auto_size.diameter_margin");
  EXPECT_EQ(refused(R"({"error_bound": 1.5})"), "model.error_bound");
  EXPECT_EQ(refused(R"({"error_bound": 0.05, "stiffness_scale": 0.1})"), "model.error_bound");
}

const char* kCatalogue =
    "name,stiffness_scale,rayleigh_fraction,quiescence_speed_fraction,quiescence_force_fraction,"
    "quiescence_quiet_steps,auto_size,bed_energy_ratio,speedup,err_max\n"
    "finest,1,0.1,0,0,50,0,0,1,0\n"
    "soft,0.1,0.1,0,0,50,0,0,3.1,0.03\n"
    "softer,0.01,0.1,0,0,50,0,0,9.5,0.12\n"
    "soft-fast,0.1,0.2,0.01,1,10,0,0.01,6.2,0.04\n";

TEST(ModelCatalogue, PicksTheFastestModelWithinTheBound) {
  const auto models = parse_model_catalogue(kCatalogue);
  ASSERT_EQ(models.size(), 4u);
  EXPECT_EQ(cheapest_within(models, 0.05).name, "soft-fast");
  EXPECT_EQ(cheapest_within(models, 0.035).name, "soft");
  EXPECT_EQ(cheapest_within(models, 0.2).name, "softer");
  EXPECT_EQ(cheapest_within(models, 0.01).name, "finest") << "nothing within 1 %: no reduction";
  EXPECT_DOUBLE_EQ(cheapest_within(models, 0.05).quiescence_speed_fraction, 0.01);
  EXPECT_DOUBLE_EQ(cheapest_within(models, 0.05).quiescence_force_fraction, 1.0);
  EXPECT_EQ(cheapest_within(models, 0.05).quiescence_quiet_steps, 10);
  EXPECT_DOUBLE_EQ(cheapest_within(models, 0.05).bed_energy_ratio, 0.01);
}

TEST(ModelCatalogue, RefusesARowWithMissingCells) {
  EXPECT_THROW(
      parse_model_catalogue("name,stiffness_scale,rayleigh_fraction,quiescence_speed_fraction,"
                            "quiescence_force_fraction,quiescence_quiet_steps,auto_size,"
                            "bed_energy_ratio,speedup,err_max\n"
                            "broken,0.1\n"),
      std::runtime_error);
}

TEST(ModelCatalogue, CompiledCatalogueHasTheFinestModel) {
  ASSERT_FALSE(measured_models().empty());
  EXPECT_EQ(measured_models().front().name, "finest");
  EXPECT_EQ(measured_models().front().stiffness_scale, 1.0);
}

TEST(ModelReduction, ErrorBoundChoosesAndSaysWhich) {
  const RunPlan plan = resolved(scene_json(0.09, 60000, R"({"error_bound": 0.5})"));
  const SceneConfig& s = plan.scene;
  const CatalogueModel expected = cheapest_within(measured_models(), 0.5);
  EXPECT_EQ(plan.model.chosen_model, expected.name);
  EXPECT_DOUBLE_EQ(plan.model.stiffness_scale, expected.stiffness_scale);
  EXPECT_DOUBLE_EQ(s.grain_material.youngs_modulus, 1e8 * expected.stiffness_scale);
  EXPECT_DOUBLE_EQ(s.numerics.rayleigh_fraction, expected.rayleigh_fraction);
  EXPECT_EQ(s.model.quiescence.enabled, expected.quiescence_speed_fraction > 0.0);
  if (expected.quiescence_speed_fraction > 0.0) {
    EXPECT_DOUBLE_EQ(s.model.quiescence.speed_fraction, expected.quiescence_speed_fraction);
    EXPECT_DOUBLE_EQ(s.model.quiescence.force_fraction, expected.quiescence_force_fraction);
    EXPECT_EQ(s.model.quiescence.quiet_steps, expected.quiescence_quiet_steps);
  }
  if (expected.bed_energy_ratio > 0.0) {
    EXPECT_DOUBLE_EQ(s.stop.bed_energy_ratio, expected.bed_energy_ratio);
  }
  EXPECT_TRUE(mentions(plan.warnings, "chose '" + expected.name + "'"));
  EXPECT_NE(expected.name, "finest") << "a 50 % bound admits a reduced model of the catalogue";
}

// The catalogue was measured at a 0.1 m drop. At 2 m (6.3 m/s) a collision is 26 % shorter
// (T_H ∝ v^{-1/5}), so its coarsest time steps fall under the collision floor: the choice must
// pass over them for a model this scene can run, and say so.
TEST(ModelReduction, ErrorBoundPassesOverModelsTooCoarseForTheScene) {
  std::string fast = scene_json(0.09, 60000, R"({"error_bound": 0.5})");
  const std::string low = "\"drop_height\": 0.1";
  fast.replace(fast.find(low), low.size(), "\"drop_height\": 2.0");
  const RunPlan plan = resolved(fast);
  const SceneConfig& s = plan.scene;
  EXPECT_NO_THROW(choose_time_step(s, impact_speed_of(s))) << plan.model.chosen_model;

  SceneConfig cheapest = scene_from_json(fast.substr(0, fast.find(", \"model\"")) + "}");
  const CatalogueModel unchecked = cheapest_within(measured_models(), 0.5);
  cheapest.numerics.rayleigh_fraction = unchecked.rayleigh_fraction;
  cheapest.grain_material.youngs_modulus *= unchecked.stiffness_scale;
  cheapest.projectile.material.youngs_modulus *= unchecked.stiffness_scale;
  bool refused = false;
  try {
    choose_time_step(cheapest, impact_speed_of(cheapest));
  } catch (const UnstableTimeStep&) {
    refused = true;
  }
  if (refused) {
    EXPECT_NE(plan.model.chosen_model, unchecked.name);
    EXPECT_TRUE(mentions(plan.warnings, "passed over")) << "the note names what was skipped";
    EXPECT_TRUE(mentions(plan.warnings, "'" + unchecked.name + "'"));
  } else {
    EXPECT_EQ(plan.model.chosen_model, unchecked.name);
  }
}

TEST(ModelReduction, ATinyBoundKeepsTheFinestModelAndTheSpecsTimeStep) {
  const RunPlan plan = resolved(scene_json(0.09, 60000, R"({"error_bound": 1e-6})"));
  const SceneConfig& s = plan.scene;
  EXPECT_EQ(plan.model.chosen_model, "finest");
  EXPECT_DOUBLE_EQ(s.grain_material.youngs_modulus, 1e8);
  EXPECT_DOUBLE_EQ(s.numerics.rayleigh_fraction, 0.1);
  EXPECT_FALSE(s.model.quiescence.enabled);
}

TEST(ModelReduction, AReducedSceneIsValidatedToo) {
  // An admissible bed in a narrow container, auto-sized to 10 D_c at h = 1 m (0.71 m across):
  // scaled to that volume its grain count passes the admission limit, so it is refused after
  // the reduction.
  auto refused = [](const std::string& json) {
    try {
      resolved(json);
    } catch (const SpecError& e) {
      return e.field();
    }
    return std::string("<accepted>");
  };
  const std::string deep =
      R"({"materials": {"projectile": {"youngs_modulus": 2e10, "poisson_ratio": 0.3,
      "density": 7865}}, "size_distribution": [{"diameter": 0.0005, "count": 3000000}],
      "container": {"diameter": 0.03, "height": 2.0},
      "projectile": {"diameter": 0.015, "drop_height": 1.0}, "model": {"auto_size": {"enabled": true,
      "diameter_margin": 10}}})";
  EXPECT_NE(refused(deep), "<accepted>") << "a 0.7 m container of 0.5 mm grains is too many grains";
}

}  // namespace
}  // namespace crater
