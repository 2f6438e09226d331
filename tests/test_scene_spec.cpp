// Scene spec: JSON parsing, defaults, validation messages, fraction rounding, bed hashing and
// the summary JSON.
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>
#include <ostream>
#include <set>
#include <string>
#include <vector>

#include "crater/admission/scene_validation.hpp"
#include "crater/files/run_summary.hpp"
#include "crater/run_plan.hpp"
#include "crater/spec/spec_adapter.hpp"
#include "crater/spec/summary_json.hpp"
#include "crater/v1/summary.pb.h"

namespace crater {
namespace {

namespace fs = std::filesystem;

// A small valid spec whose top-level sections can be replaced one by one.
class Spec {
 public:
  Spec& set(const std::string& key, const std::string& value) {
    sections_[key] = value;
    return *this;
  }
  Spec& erase(const std::string& key) {
    sections_.erase(key);
    return *this;
  }
  std::string json() const {
    std::string text = "{";
    for (const auto& [key, value] : sections_) {
      if (text.size() > 1) text += ",\n";
      text += "\"" + key + "\": " + value;
    }
    return text + "}";
  }

 private:
  std::map<std::string, std::string> sections_ = {
      {"name", R"("unit-test bed")"},
      {"materials",
       R"({"projectile": {"youngs_modulus": 2e10, "poisson_ratio": 0.3, "density": 7865}})"},
      {"size_distribution",
       R"([{"diameter": 0.001, "count": 100}, {"diameter": 0.0015, "count": 50},
           {"diameter": 0.002, "count": 20}])"},
      {"projectile", R"({"diameter": 0.015, "drop_height": 0.1})"},
  };
};

// The field a spec is refused for, or "<accepted>".
std::string refused_field(const std::string& json) {
  try {
    resolve(scene_from_json(json));  // admitted: read, validated and resolved
  } catch (const SpecError& error) {
    return error.field();
  }
  return "<accepted>";
}

std::string refusal_message(const std::string& json) {
  try {
    resolve(scene_from_json(json));  // admitted: read, validated and resolved
  } catch (const SpecError& error) {
    return error.what();
  }
  return "<accepted>";
}

TEST(SceneSpec, EveryDeployedSceneParsesAndValidates) {
  const fs::path dir = fs::path(CRATER_SOURCE_DIR) / "deploy" / "scenes";
  int scenes = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    SCOPED_TRACE(entry.path().filename().string());
    SceneConfig config;
    EXPECT_NO_THROW(config = resolve(load_scene_file(entry.path().string())).scene);
    EXPECT_FALSE(config.spec_json.empty());
    ++scenes;
  }
  EXPECT_GE(scenes, 3);
}

TEST(SceneSpec, TinySceneValues) {
  const SceneConfig c =
      load_scene_file((fs::path(CRATER_SOURCE_DIR) / "deploy/scenes/tiny.json").string());
  // What the spec asks for; the run scales both moduli by model.stiffness_scale 0.1.
  EXPECT_DOUBLE_EQ(c.grain_material.youngs_modulus, 1e8);
  EXPECT_DOUBLE_EQ(c.projectile.material.youngs_modulus, 2e11);
  const SceneConfig run = resolve(c).scene;
  EXPECT_DOUBLE_EQ(run.grain_material.youngs_modulus, 1e7);
  EXPECT_DOUBLE_EQ(run.projectile.material.youngs_modulus, 2e10);
  EXPECT_DOUBLE_EQ(c.wall_material.youngs_modulus, 2e11);
  EXPECT_DOUBLE_EQ(c.grain_grain.friction, 0.52);
  EXPECT_DOUBLE_EQ(c.grain_projectile.rolling_friction, 0.05);
  ASSERT_EQ(c.size_distribution.size(), 5u);
  EXPECT_DOUBLE_EQ(c.size_distribution[2].diameter, 0.0025);
  EXPECT_EQ(c.size_distribution[2].count, 3250);
  EXPECT_EQ(c.bed.seed, 7u);
  EXPECT_DOUBLE_EQ(c.bed.settling_friction, 0.3);
  EXPECT_DOUBLE_EQ(c.projectile.drop_height, 0.05);
  EXPECT_DOUBLE_EQ(c.stop.max_time, 0.15);
  EXPECT_DOUBLE_EQ(c.numerics.time_step, 0.0);  // derived from rayleigh_fraction
}

TEST(SceneSpec, AbsentFieldsKeepSceneConfigDefaults) {
  const SceneConfig c = scene_from_json(Spec().erase("name").json());
  const SceneConfig d;
  EXPECT_EQ(c.name, d.name);
  EXPECT_DOUBLE_EQ(c.grain_material.youngs_modulus, d.grain_material.youngs_modulus);
  EXPECT_DOUBLE_EQ(c.wall_material.density, d.wall_material.density);
  EXPECT_DOUBLE_EQ(c.grain_grain.friction, d.grain_grain.friction);
  EXPECT_DOUBLE_EQ(c.grain_wall.rolling_friction, d.grain_wall.rolling_friction);
  EXPECT_DOUBLE_EQ(c.container.diameter, d.container.diameter);
  EXPECT_DOUBLE_EQ(c.bed.settling_friction, d.bed.settling_friction);
  EXPECT_EQ(c.bed.trim, d.bed.trim);
  EXPECT_DOUBLE_EQ(c.numerics.gravity, d.numerics.gravity);
  EXPECT_DOUBLE_EQ(c.numerics.max_overlap_fraction, d.numerics.max_overlap_fraction);
  EXPECT_DOUBLE_EQ(c.outputs.kinematics_interval, d.outputs.kinematics_interval);
  EXPECT_DOUBLE_EQ(c.stop.rest_duration, d.stop.rest_duration);
  EXPECT_EQ(c.projectile.spin, d.projectile.spin);
}

TEST(SceneSpec, ExplicitZeroAndFalseAreNotDefaults) {
  const SceneConfig c =
      scene_from_json(Spec().set("bed", R"({"trim": false, "settling_friction": 0})").json());
  EXPECT_FALSE(c.bed.trim);
  EXPECT_DOUBLE_EQ(c.bed.settling_friction, 0.0);
}

TEST(SceneSpec, StoresTheSubmittedJsonVerbatim) {
  const std::string json = Spec().json();
  EXPECT_EQ(scene_from_json(json).spec_json, json);
}

TEST(SceneSpec, AcceptsLowerCamelNamesAndSpin) {
  const SceneConfig c =
      scene_from_json(Spec().set("projectile", R"({"dropHeight": 0.2, "spin": {"y": 50}})").json());
  EXPECT_DOUBLE_EQ(c.projectile.drop_height, 0.2);
  EXPECT_EQ(c.projectile.spin, Vec3(0, 50, 0));
}

// ---------------------------------------------------------------------------------------------
// Refused specs: each names the offending field.

struct BadSpec {
  const char* label;
  std::string json;
  std::string field;
};

void PrintTo(const BadSpec& bad, std::ostream* out) { *out << bad.label; }

class RefusedSpec : public testing::TestWithParam<BadSpec> {};

TEST_P(RefusedSpec, NamesTheField) {
  const BadSpec& bad = GetParam();
  EXPECT_EQ(refused_field(bad.json), bad.field) << refusal_message(bad.json);
}

std::string with_classes(const std::string& classes, const std::string& total_count = "") {
  Spec spec;
  spec.set("size_distribution", classes);
  if (!total_count.empty()) spec.set("total_count", total_count);
  return spec.json();
}

std::string with_grain(const std::string& grain) {
  return Spec()
      .set("materials", R"({"grain": )" + grain +
                            R"(, "projectile": {"youngs_modulus": 2e10, "poisson_ratio": 0.3,
                                                "density": 7865}})")
      .json();
}

const BadSpec kBadSpecs[] = {
    {"NegativeCheckpointInterval", Spec().set("numerics", R"({"checkpoint_interval": -1})").json(),
     "numerics.checkpoint_interval"},
    {"HugeCheckpointInterval", Spec().set("numerics", R"({"checkpoint_interval": 2e6})").json(),
     "numerics.checkpoint_interval"},
    {"HotSkinThinnerThanTheSkin", Spec().set("numerics", R"({"hot_skin_factor": 0.5})").json(),
     "numerics.hot_skin_factor"},
    // At skin_fraction 0.1 the hot skin reaches at most 1 + 1/0.1 = 11 skins.
    {"HotSkinBeyondTheCells", Spec().set("numerics", R"({"hot_skin_factor": 11.5})").json(),
     "numerics.hot_skin_factor"},
    {"NegativeGrainDiameter", with_classes(R"([{"diameter": -0.001, "count": 10}])"),
     "size_distribution[0].diameter"},
    {"NegativeProjectileDiameter", Spec().set("projectile", R"({"diameter": -0.01})").json(),
     "projectile.diameter"},
    {"RestitutionZero", Spec().set("coefficients", R"({"grain_grain": {"restitution": 0}})").json(),
     "coefficients.grain_grain.restitution"},
    {"RestitutionAboveOne",
     Spec().set("coefficients", R"({"grain_projectile": {"restitution": 1.5}})").json(),
     "coefficients.grain_projectile.restitution"},
    {"NegativeFriction", Spec().set("coefficients", R"({"grain_wall": {"friction": -0.1}})").json(),
     "coefficients.grain_wall.friction"},
    {"CountZero",
     with_classes(R"([{"diameter": 0.001, "count": 10}, {"diameter": 0.0012, "count": 10},
                      {"diameter": 0.0014, "count": 0}])"),
     "size_distribution[2].count"},
    {"CountMissing", with_classes(R"([{"diameter": 0.001}])"), "size_distribution[0].count"},
    {"NoSizeClasses", with_classes("[]"), "size_distribution"},
    {"TooManyGrains", with_classes(R"([{"diameter": 0.001, "count": 60000000}])"),
     "size_distribution[0].count"},
    {"GrainTooLargeForContainer", with_classes(R"([{"diameter": 0.04, "count": 1}])"),
     "size_distribution[0].diameter"},
    {"ProjectileAsWideAsContainer", Spec().set("projectile", R"({"diameter": 0.125})").json(),
     "projectile.diameter"},
    {"UnknownRollingModel", Spec().set("contact_law", R"({"rolling": "epsd4"})").json(),
     "contact_law.rolling"},
    {"UnknownTangentialModel", Spec().set("contact_law", R"({"tangential": "hooke"})").json(),
     "contact_law.tangential"},
    {"RollingStiffnessFactorZero",
     Spec().set("contact_law", R"({"rolling_stiffness_factor": 0})").json(),
     "contact_law.rolling_stiffness_factor"},
    {"NegativeRollingDamping",
     Spec().set("contact_law", R"({"rolling_viscous_damping": -1})").json(),
     "contact_law.rolling_viscous_damping"},
    {"UnknownProjectileField", Spec().set("projectile", R"({"diamter": 0.01})").json(),
     "projectile.diamter"},
    {"UnknownMaterialField", with_grain(R"({"E": 1e8})"), "materials.grain.E"},
    {"UnknownTopLevelField", Spec().set("projectil", "{}").json(), "projectil"},
    {"UnknownSizeClassField",
     with_classes(R"([{"diameter": 0.001, "count": 1}, {"diameter": 0.001, "cont": 1}])"),
     "size_distribution[1].cont"},
    {"WrongType", Spec().set("bed", R"({"seed": -1})").json(), "bed.seed"},
    {"MalformedJson", R"({"projectile": {"diameter": 0.01)", ""},
    {"NotAnObject", "[1, 2]", ""},
    {"Empty", "", ""},
    {"NanModulus", with_grain(R"({"youngs_modulus": "NaN"})"), "materials.grain.youngs_modulus"},
    {"InfiniteDensity", with_grain(R"({"density": "Infinity"})"), "materials.grain.density"},
    {"HugeModulus", with_grain(R"({"youngs_modulus": 1e300})"), "materials.grain.youngs_modulus"},
    {"BeyondDouble", with_grain(R"({"youngs_modulus": 1e400})"), "materials.grain.youngs_modulus"},
    {"PoissonHalf", with_grain(R"({"poisson_ratio": 0.5})"), "materials.grain.poisson_ratio"},
    {"ProjectileModulusZero",
     Spec()
         .set("materials",
              R"({"projectile": {"youngs_modulus": 0, "poisson_ratio": 0.3, "density": 7865}})")
         .json(),
     "materials.projectile.youngs_modulus"},
    {"NanSpin", Spec().set("projectile", R"({"spin": {"x": "NaN"}})").json(), "projectile.spin.x"},
    {"HugeSpin", Spec().set("projectile", R"({"spin": {"x": 8e4, "z": 8e4}})").json(),
     "projectile.spin"},
    {"NoImpactSpeed", Spec().set("projectile", R"({"drop_height": 0, "impact_speed": 0})").json(),
     "projectile.drop_height"},
    {"TooFast", Spec().set("projectile", R"({"impact_speed": 2000})").json(),
     "projectile.impact_speed"},
    {"HugeGravity", Spec().set("numerics", R"({"gravity": 1e300})").json(), "numerics.gravity"},
    {"TimeStepAboveRayleigh", Spec().set("numerics", R"({"time_step": 1e-3})").json(),
     "numerics.time_step"},
    {"NegativeTimeStep", Spec().set("numerics", R"({"time_step": -1e-7})").json(),
     "numerics.time_step"},
    {"DenseInsertionCloud", Spec().set("bed", R"({"insertion_packing_fraction": 0.6})").json(),
     "bed.insertion_packing_fraction"},
    {"NegativeInsertionDiameter", Spec().set("bed", R"({"insertion_diameter": -0.01})").json(),
     "bed.insertion_diameter"},
    {"InsertionWiderThanContainer", Spec().set("bed", R"({"insertion_diameter": 0.2})").json(),
     "bed.insertion_diameter"},
    {"InsertionNarrowerThanAGrain", Spec().set("bed", R"({"insertion_diameter": 0.0015})").json(),
     "bed.insertion_diameter"},
    {"BedStepBeyondTheStableLimit", Spec().set("bed", R"({"rayleigh_fraction": 0.6})").json(),
     "bed.rayleigh_fraction"},
    {"NegativeBedStep", Spec().set("bed", R"({"rayleigh_fraction": -0.1})").json(),
     "bed.rayleigh_fraction"},
    {"SettleEnergyRatioOne", Spec().set("bed", R"({"settle_energy_ratio": 1})").json(),
     "bed.settle_energy_ratio"},
    {"UnknownTrimRule", Spec().set("bed", R"({"trim_rule": "tops"})").json(), "bed.trim_rule"},
    {"TrimPlaneTooDeep", Spec().set("bed", R"({"trim_depth": 6})").json(), "bed.trim_depth"},
    {"TrimPlaneAboveTheTop", Spec().set("bed", R"({"trim_depth": -1})").json(), "bed.trim_depth"},
    {"ZeroInterval", Spec().set("outputs", R"({"field_interval": 0})").json(),
     "outputs.field_interval"},
    {"NegativeCellSize", Spec().set("outputs", R"({"height_map_cell_size": -1})").json(),
     "outputs.height_map_cell_size"},
    {"RestLongerThanRun", Spec().set("stop", R"({"max_time": 0.1, "rest_duration": 0.2})").json(),
     "stop.rest_duration"},
    {"NegativeRestSpeed", Spec().set("stop", R"({"rest_speed": -1})").json(), "stop.rest_speed"},
    {"EmptyName", Spec().set("name", R"("")").json(), "name"},
    {"ContainerTooShort", Spec().set("container", R"({"height": 0.00001})").json(),
     "container.height"},
    {"FractionsNotSummingToOne",
     with_classes(R"([{"diameter": 0.001, "fraction": 0.5}, {"diameter": 0.002, "fraction": 0.4}])",
                  "100"),
     "size_distribution"},
    {"FractionsWithCounts",
     with_classes(R"([{"diameter": 0.001, "count": 50}, {"diameter": 0.002, "fraction": 0.5}])",
                  "100"),
     "size_distribution[0].count"},
    {"FractionsWithoutTotal",
     with_classes(
         R"([{"diameter": 0.001, "fraction": 0.5}, {"diameter": 0.002, "fraction": 0.5}])"),
     "total_count"},
    {"TotalWithCounts", with_classes(R"([{"diameter": 0.001, "count": 50}])", "100"),
     "total_count"},
    {"FractionGivingNoGrain",
     with_classes(R"([{"diameter": 0.001, "fraction": 0.9999999},
                      {"diameter": 0.002, "fraction": 0.0000001}])",
                  "100"),
     "size_distribution[1].fraction"},
};

INSTANTIATE_TEST_SUITE_P(SceneSpec, RefusedSpec, testing::ValuesIn(kBadSpecs),
                         [](const testing::TestParamInfo<BadSpec>& param_info) {
                           return std::string(param_info.param.label);
                         });

TEST(SceneSpec, MessageNamesFieldBoundAndValue) {
  EXPECT_EQ(refusal_message(Spec().set("projectile", R"({"diameter": 0.2})").json()),
            "projectile.diameter: must be in (0, 0.125) m (smaller than container.diameter), "
            "got 0.2");
}

TEST(SceneSpec, UnknownFieldMessageStartsWithTheField) {
  const std::string message =
      refusal_message(Spec().set("projectile", R"({"diamter": 0.01})").json());
  EXPECT_EQ(message, "projectile.diamter: unknown field (did you mean diameter?)");
}

TEST(SceneSpec, MalformedJsonMessageSaysWhere) {
  const std::string message = refusal_message("{\"projectile\": ");
  EXPECT_EQ(message, "not valid JSON at line 1, column 16: expected a value");
}

TEST(SceneSpec, ContainerTooShortNamesTheNeededHeight) {
  // 1000 grains of 2 mm: 4.19e-6 m³ / 0.3 over π 0.05² → 1.78 mm needed.
  const std::string message =
      refusal_message(Spec()
                          .set("size_distribution", R"([{"diameter": 0.002, "count": 1000}])")
                          .set("container", R"({"diameter": 0.1, "height": 0.001})")
                          .json());
  EXPECT_NE(message.find("container.height: must be >= 0.00177778 m"), std::string::npos)
      << message;
}

// The largest grain of Spec() is 2 mm and its container 125 mm wide.
TEST(SceneSpec, InsertionDiameterMessageNamesTheRange) {
  EXPECT_EQ(refusal_message(Spec().set("bed", R"({"insertion_diameter": 0.001})").json()),
            "bed.insertion_diameter: must be in [0.002, 0.125] m (0: the container's; else from "
            "the largest grain diameter to container.diameter), got 0.001");
  EXPECT_EQ(scene_from_json(Spec().set("bed", R"({"insertion_diameter": 0.03})").json())
                .bed.insertion_diameter,
            0.03);
  EXPECT_EQ(scene_from_json(Spec().json()).bed.insertion_diameter, 0.0);
}

// A narrow column needs a taller cloud: 1000 grains of 2 mm at 0.3 in a 20 mm column need
// 4.19e-6 m³ / 0.3 / (π 0.01²) = 44.4 mm.
TEST(SceneSpec, NarrowInsertionColumnNeedsATallerContainer) {
  const std::string message =
      refusal_message(Spec()
                          .set("size_distribution", R"([{"diameter": 0.002, "count": 1000}])")
                          .set("container", R"({"diameter": 0.1, "height": 0.04})")
                          .set("bed", R"({"insertion_diameter": 0.02})")
                          .json());
  EXPECT_NE(message.find("container.height: must be >= 0.0444444 m"), std::string::npos) << message;
}

TEST(SceneSpec, LoadSceneFileNamesUnreadablePath) {
  try {
    load_scene_file("no/such/scene.json");
    FAIL() << "accepted a missing file";
  } catch (const SpecError& error) {
    EXPECT_NE(std::string(error.what()).find("no/such/scene.json"), std::string::npos);
  }
}

// ---------------------------------------------------------------------------------------------
// Fractions become integer counts.

std::vector<std::int64_t> counts_of(const SceneConfig& config) {
  std::vector<std::int64_t> counts;
  for (const SizeClass& c : config.size_distribution) counts.push_back(c.count);
  return counts;
}

TEST(SceneSpec, FractionsBecomeCountsSummingToTotal) {
  // Exact shares 0.7, 1.4, 2.1, 2.8: floors give 5, the largest remainders take the other 2.
  const std::string classes = R"([{"diameter": 0.001, "fraction": 0.1},
                                   {"diameter": 0.0012, "fraction": 0.2},
                                   {"diameter": 0.0014, "fraction": 0.3},
                                   {"diameter": 0.0016, "fraction": 0.4}])";
  EXPECT_EQ(counts_of(scene_from_json(with_classes(classes, "7"))),
            (std::vector<std::int64_t>{1, 1, 2, 3}));
}

TEST(SceneSpec, PaperShapeFractionsSumExactly) {
  // The paper's 1:6:30:6:1 shape, fractions rounded to 7 digits (sum within 1e-6 of 1).
  const std::string json = with_classes(R"([{"diameter": 0.001, "fraction": 0.0227273},
                       {"diameter": 0.0012, "fraction": 0.1363636},
                       {"diameter": 0.0014, "fraction": 0.6818182},
                       {"diameter": 0.0016, "fraction": 0.1363636},
                       {"diameter": 0.0018, "fraction": 0.0227273}])",
                                        "100003");
  const std::vector<std::int64_t> counts = counts_of(scene_from_json(json));
  EXPECT_EQ(std::accumulate(counts.begin(), counts.end(), std::int64_t{0}), 100003);
  EXPECT_NEAR(static_cast<double>(counts[2]), 0.6818182 * 100003, 1.0);
}

// ---------------------------------------------------------------------------------------------
// Prepared-bed identity.

TEST(SceneSpec, BedHashIgnoresTheProjectile) {
  const SceneConfig a = scene_from_json(Spec().json());
  const SceneConfig b = scene_from_json(
      Spec()
          .set("projectile", R"({"diameter": 0.02, "drop_height": 1.0, "spin": {"y": 10}})")
          .set("stop", R"({"max_time": 0.1})")
          .json());
  EXPECT_EQ(bed_spec_hash(a), bed_spec_hash(b));
  EXPECT_EQ(bed_spec_key(a), bed_spec_key(b));
  EXPECT_EQ(bed_spec_key(a).find("projectile"), std::string::npos) << bed_spec_key(a);
}

TEST(SceneSpec, BedHashEqualForDropHeightOnly) {
  const SceneConfig a = scene_from_json(Spec().set("projectile", R"({"drop_height": 0.1})").json());
  const SceneConfig b = scene_from_json(Spec().set("projectile", R"({"drop_height": 0.5})").json());
  EXPECT_EQ(bed_spec_hash(a), bed_spec_hash(b));
}

TEST(SceneSpec, CheckpointIntervalDefaultsAndIsNotPartOfTheBed) {
  EXPECT_DOUBLE_EQ(scene_from_json(Spec().json()).numerics.checkpoint_interval, 600.0);
  const SceneConfig a =
      scene_from_json(Spec().set("numerics", R"({"checkpoint_interval": 0})").json());
  const SceneConfig b =
      scene_from_json(Spec().set("numerics", R"({"checkpoint_interval": 5})").json());
  EXPECT_DOUBLE_EQ(a.numerics.checkpoint_interval, 0.0);
  EXPECT_EQ(bed_spec_hash(a), bed_spec_hash(b));
}

TEST(SceneSpec, HotSkinFactorDefaultsToFourAndIsNotPartOfTheBed) {
  EXPECT_DOUBLE_EQ(scene_from_json(Spec().json()).numerics.hot_skin_factor, 4.0);
  const SceneConfig a = scene_from_json(Spec().set("numerics", R"({"hot_skin_factor": 1})").json());
  EXPECT_DOUBLE_EQ(a.numerics.hot_skin_factor, 1.0);
  EXPECT_EQ(bed_spec_hash(a), bed_spec_hash(scene_from_json(Spec().json())));
}

// The cells reach 1 + 1/skin_fraction skins (validate_numerics): at skin_fraction 0.5 that is 3,
// so the unset default must be 3 there, and the spec valid, not refused for a field it lacks.
TEST(SceneSpec, HotSkinFactorDefaultIsCappedByAThickSkin) {
  const SceneConfig a = scene_from_json(Spec().set("numerics", R"({"skin_fraction": 0.5})").json());
  EXPECT_DOUBLE_EQ(a.numerics.hot_skin_factor, 3.0);
  const SceneConfig b = scene_from_json(Spec().set("numerics", R"({"skin_fraction": 0.2})").json());
  EXPECT_DOUBLE_EQ(b.numerics.hot_skin_factor, 4.0);
}

TEST(SceneSpec, BedHashChangesWithTheBed) {
  const SceneConfig a = scene_from_json(Spec().set("bed", R"({"seed": 1})").json());
  const SceneConfig b = scene_from_json(Spec().set("bed", R"({"seed": 2})").json());
  const SceneConfig c = scene_from_json(Spec().set("bed", R"({"settling_friction": 0.1})").json());
  EXPECT_NE(bed_spec_hash(a), bed_spec_hash(b));
  EXPECT_NE(bed_spec_hash(a), bed_spec_hash(c));
}

// A pour is another bed; beds prepared before the field existed keep their hash (the key
// leaves the field out at 0, the container's column).
TEST(SceneSpec, BedHashChangesWithTheInsertionColumnOnly) {
  const SceneConfig a = scene_from_json(Spec().json());
  const SceneConfig b =
      scene_from_json(Spec().set("bed", R"({"insertion_diameter": 0.03})").json());
  const SceneConfig c = scene_from_json(Spec().set("bed", R"({"insertion_diameter": 0})").json());
  EXPECT_NE(bed_spec_hash(a), bed_spec_hash(b));
  EXPECT_EQ(bed_spec_hash(a), bed_spec_hash(c));
  EXPECT_EQ(bed_spec_key(a).find("insertion_diameter"), std::string::npos) << bed_spec_key(a);
}

TEST(SceneSpec, TrimRuleMessageNamesTheChoices) {
  EXPECT_EQ(refusal_message(Spec().set("bed", R"({"trim_rule": "tops"})").json()),
            "bed.trim_rule: must be one of \"centres\", \"whole_grains\", got \"tops\"");
  EXPECT_EQ(refusal_message(Spec().set("bed", R"({"trim_depth": 6})").json()),
            "bed.trim_depth: must be in [0, 5] mean grain diameters (0: the lowest column top), "
            "got 6");
  EXPECT_EQ(scene_from_json(Spec().json()).bed.trim_rule, TrimRule::kCentres);
  const SceneConfig c = scene_from_json(
      Spec().set("bed", R"({"trim_rule": "whole_grains", "trim_depth": 1})").json());
  EXPECT_EQ(c.bed.trim_rule, TrimRule::kWholeGrains);
  EXPECT_DOUBLE_EQ(c.bed.trim_depth, 1.0);
}

// Another trim is another bed; the defaults (every bed trimmed before the fields existed) are
// left out of the key, so those beds keep their hash.
TEST(SceneSpec, BedHashChangesWithTheTrimRuleAndDepthOnly) {
  const SceneConfig a = scene_from_json(Spec().json());
  const SceneConfig centres =
      scene_from_json(Spec().set("bed", R"({"trim_rule": "centres", "trim_depth": 0})").json());
  const SceneConfig whole =
      scene_from_json(Spec().set("bed", R"({"trim_rule": "whole_grains"})").json());
  const SceneConfig deeper = scene_from_json(Spec().set("bed", R"({"trim_depth": 1})").json());
  EXPECT_EQ(bed_spec_hash(a), bed_spec_hash(centres));
  EXPECT_NE(bed_spec_hash(a), bed_spec_hash(whole));
  EXPECT_NE(bed_spec_hash(a), bed_spec_hash(deeper));
  EXPECT_NE(bed_spec_hash(whole), bed_spec_hash(deeper));
  EXPECT_EQ(bed_spec_key(a).find("trim_"), std::string::npos) << bed_spec_key(a);
  // Untrimmed, the rule and depth do not make another bed.
  const SceneConfig untrimmed = scene_from_json(Spec().set("bed", R"({"trim": false})").json());
  const SceneConfig untrimmed_whole = scene_from_json(
      Spec().set("bed", R"({"trim": false, "trim_rule": "whole_grains", "trim_depth": 2})").json());
  EXPECT_EQ(bed_spec_hash(untrimmed), bed_spec_hash(untrimmed_whole));
}

// A bed prepared at another step is another bed (a coarser step packs denser,
// docs/performance.md); beds prepared before the field existed keep their hash.
TEST(SceneSpec, BedHashChangesWithTheBedsOwnStepOnly) {
  const SceneConfig a = scene_from_json(Spec().json());
  const SceneConfig b = scene_from_json(Spec().set("bed", R"({"rayleigh_fraction": 0.25})").json());
  const SceneConfig c = scene_from_json(Spec().set("bed", R"({"rayleigh_fraction": 0})").json());
  EXPECT_NE(bed_spec_hash(a), bed_spec_hash(b));
  EXPECT_EQ(bed_spec_hash(a), bed_spec_hash(c));
  EXPECT_EQ(bed_spec_key(a).find("\"rayleigh_fraction\":0.25"), std::string::npos);
  EXPECT_NE(bed_spec_key(b).find("\"rayleigh_fraction\":0.25"), std::string::npos)
      << bed_spec_key(b);
}

// A bed settled with one contact law is another bed than one settled with another.
TEST(SceneSpec, BedHashChangesWithTheContactLaw) {
  const SceneConfig a = scene_from_json(Spec().json());
  const SceneConfig b = scene_from_json(Spec().set("contact_law", R"({"rolling": "epsd"})").json());
  const SceneConfig c =
      scene_from_json(Spec().set("contact_law", R"({"tangential": "lammps"})").json());
  EXPECT_NE(bed_spec_hash(a), bed_spec_hash(b));
  EXPECT_NE(bed_spec_hash(a), bed_spec_hash(c));
  EXPECT_EQ(bed_contact_law(bed_spec_key(b)).rolling, RollingModel::kEpsd);
  EXPECT_EQ(bed_contact_law(bed_spec_key(c)).tangential, TangentialModel::kCappedSpringDashpot);
}

// The defaults are LIGGGHTS' forms for the paper's input (docs/engine.md says why).
TEST(SceneSpec, ContactLawDefaultsToLiggghtsForms) {
  const SceneConfig a = scene_from_json(Spec().json());
  EXPECT_EQ(a.contact_law.rolling, RollingModel::kEpsd2);
  EXPECT_EQ(a.contact_law.tangential, TangentialModel::kLiggghtsHistory);
  const SceneConfig b = scene_from_json(
      Spec().set("contact_law", R"({"rolling": "angle_spring", "tangential": "lammps"})").json());
  EXPECT_EQ(b.contact_law.rolling, RollingModel::kAngleSpring);
  EXPECT_EQ(b.contact_law.tangential, TangentialModel::kCappedSpringDashpot);
}

// Beds written before the law was part of the bed spec ran crater's earlier forms.
TEST(SceneSpec, BedWithoutContactLawRanTheEarlierForms) {
  const ContactSubModels law = bed_contact_law(R"({"bed": {"seed": 3}})");
  EXPECT_EQ(law.rolling, RollingModel::kAngleSpring);
  EXPECT_EQ(law.tangential, TangentialModel::kCappedSpringDashpot);
}

TEST(SceneSpec, BedHashIsSixteenHexDigits) {
  const std::string hash = bed_spec_hash(scene_from_json(Spec().json()));
  ASSERT_EQ(hash.size(), 16u);
  EXPECT_EQ(hash.find_first_not_of("0123456789abcdef"), std::string::npos) << hash;
}

TEST(SceneSpec, BedKeyListsCountsEvenWhenGivenAsFractions) {
  const SceneConfig by_counts = scene_from_json(
      with_classes(R"([{"diameter": 0.001, "count": 3}, {"diameter": 0.002, "count": 1}])"));
  const SceneConfig by_fractions = scene_from_json(with_classes(
      R"([{"diameter": 0.001, "fraction": 0.75}, {"diameter": 0.002, "fraction": 0.25}])", "4"));
  EXPECT_EQ(bed_spec_key(by_counts), bed_spec_key(by_fractions));
}

// ---------------------------------------------------------------------------------------------
// Summary.

TEST(SummaryJson, PrintsEveryFieldWithUnitNames) {
  RunResult result;
  result.observables.penetration_depth = 0.0123;
  result.observables.revolution_angle = Vec3(0.0, 1.5, 0.0);
  result.statistics.grains = 4770;
  result.statistics.stop_reason = "rest";
  result.warnings = {"phi missed"};
  const std::string json = summary_json(result);
  EXPECT_NE(json.find("\"penetration_depth_m\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"rebound_m\": 0"), std::string::npos) << json;  // zeros are printed

  v1::RunSummary back;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(json, &back).ok());
  EXPECT_DOUBLE_EQ(back.penetration_depth_m(), 0.0123);
  ASSERT_EQ(back.revolution_angle_rad_size(), 3);
  EXPECT_DOUBLE_EQ(back.revolution_angle_rad(1), 1.5);
  EXPECT_EQ(back.grains(), 4770);
  EXPECT_EQ(back.stop_reason(), "rest");
  ASSERT_EQ(back.warnings_size(), 1);
}

// The one summary list names every field of RunSummary and ModelUsed once, so summary.json and
// the result file's summary group (both written from it) cannot drift apart.
TEST(SummaryJson, TheSummaryListNamesEveryProtoFieldOnce) {
  std::multiset<std::string> named;
  for (const SummaryEntry& entry : summary_entries(RunResult{})) named.insert(entry.name);
  std::multiset<std::string> fields;
  const google::protobuf::Descriptor* summary = v1::RunSummary::descriptor();
  for (int i = 0; i < summary->field_count(); ++i) {
    const google::protobuf::FieldDescriptor* field = summary->field(i);
    if (field->message_type() == nullptr) {
      fields.insert(field->name());
      continue;
    }
    for (int j = 0; j < field->message_type()->field_count(); ++j) {
      fields.insert(field->name() + "." + field->message_type()->field(j)->name());
    }
  }
  EXPECT_EQ(named, fields);
}

// ---------------------------------------------------------------------------------------------
// validate_scene on plain SceneConfig (the server's path).

SceneConfig valid_config() {
  SceneConfig c;
  c.projectile.material = {2e10, 0.3, 7865};
  c.size_distribution = {{0.001, 100}};
  return c;
}

TEST(ValidateScene, AcceptsDefaultsWithGrainsAndProjectileMaterial) {
  EXPECT_NO_THROW(validate_scene(valid_config()));
}

TEST(ValidateScene, RefusesNanAnywhere) {
  SceneConfig c = valid_config();
  c.outputs.acceleration_window = std::nan("");
  try {
    validate_scene(c);
    FAIL() << "accepted NaN";
  } catch (const SpecError& error) {
    EXPECT_EQ(error.field(), "outputs.acceleration_window");
    EXPECT_NE(std::string(error.what()).find("got nan"), std::string::npos) << error.what();
  }
}

TEST(ValidateScene, ImpactSpeedAloneIsEnough) {
  SceneConfig c = valid_config();
  c.projectile.drop_height = 0.0;
  c.projectile.impact_speed = 3.0;
  EXPECT_NO_THROW(validate_scene(c));
}

}  // namespace
}  // namespace crater
