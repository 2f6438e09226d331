// What an independent client found in spec admission (issue 12): a projectile without a
// material, impacts the solver can only fail at its first steps, error messages that do not
// start with the field, duplicate keys, strings read as bools, bytes that are not UTF-8.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <string>

#include "crater/admission/impact_admission.hpp"
#include "crater/admission/scene_validation.hpp"
#include "crater/run_plan.hpp"
#include "crater/spec/spec_adapter.hpp"

namespace crater {
namespace {

const std::string kMaterials =
    R"("grain": {"youngs_modulus": 1e8, "poisson_ratio": 0.3, "density": 2600},
    "projectile": {"youngs_modulus": 2e11, "poisson_ratio": 0.3, "density": 7865})";
const std::string kProjectile = R"("diameter": 0.015, "drop_height": 0.1)";

// tiny.json's physics in one line each, so a test can replace one piece of text.
std::string spec(const std::string& materials = kMaterials,
                 const std::string& projectile = kProjectile, const std::string& extra = "") {
  return R"({"name": "admission", "materials": {)" + materials +
         R"(}, "size_distribution": [{"diameter": 0.002, "count": 300}], "projectile": {)" +
         projectile + "}" + extra + "}";
}

struct Refusal {
  std::string field;
  std::string message;
};

Refusal refusal(const std::string& json) {
  try {
    resolve(scene_from_json(json));  // the impact's limits are resolve()'s
  } catch (const SpecError& e) {
    return {e.field(), e.what()};
  }
  return {"<accepted>", ""};
}

// The first number after `marker` in text (NaN when absent).
double number_after(const std::string& text, const std::string& marker) {
  const auto at = text.find(marker);
  return at == std::string::npos ? NAN : std::stod(text.substr(at + marker.size()));
}

TEST(SpecAdmission, AProjectileWithoutMaterialIsRefused) {
  EXPECT_EQ(
      refusal(spec(R"("grain": {"youngs_modulus": 1e8, "poisson_ratio": 0.3, "density": 2600})"))
          .field,
      "materials.projectile");
  EXPECT_EQ(refusal(spec(R"("projectile": {"youngs_modulus": 2e11, "poisson_ratio": 0.3})")).field,
            "materials.projectile.density");
  EXPECT_EQ(refusal(spec()).field, "<accepted>");
}

// Found by fuzz_spec_json (issue 32): a key or a value holding a NUL (JSON's \u0000) cut the
// message at the NUL, since what() is a C string: "coefficients.grain_g" with no reason.
// Control characters are now shown escaped and the message is whole.
TEST(SpecAdmission, AKeyOrValueWithANulGivesAWholeMessage) {
  const Refusal key = refusal(spec(kMaterials, kProjectile, R"(, "grain_g\u0000rain": 1)"));
  EXPECT_EQ(key.message, "grain_g\\u0000rain: unknown field");
  EXPECT_EQ(key.field, "grain_g\\u0000rain");
  const Refusal value =
      refusal(spec(kMaterials, kProjectile, R"(, "contact_law": {"rolling": "a\u0000b"})"));
  EXPECT_EQ(value.field, "contact_law.rolling");
  EXPECT_NE(value.message.find(R"(got "a\u0000b")"), std::string::npos) << value.message;
}

// The solver's time-step and overlap checks run at admission and name the limit they found;
// just inside the limit is accepted, just outside refused (bisection on the same checks).
TEST(SpecAdmission, AnImpactTooFastIsRefusedWithTheLargestSpeed) {
  const Refusal fast = refusal(spec(kMaterials, R"("diameter": 0.015, "impact_speed": 999)"));
  ASSERT_EQ(fast.field, "projectile.impact_speed") << fast.message;
  const double v_max = number_after(fast.message, "at most ");
  ASSERT_TRUE(v_max > 1.0 && v_max < 999.0) << fast.message;
  const auto at = [&](double v) {
    return spec(kMaterials, R"("diameter": 0.015, "impact_speed": )" + std::to_string(v));
  };
  EXPECT_EQ(refusal(at(0.99 * v_max)).field, "<accepted>");
  EXPECT_EQ(refusal(at(1.02 * v_max)).field, "projectile.impact_speed");

  const Refusal high = refusal(spec(kMaterials, R"("diameter": 0.015, "drop_height": 1e4)"));
  EXPECT_EQ(high.field, "projectile.drop_height") << high.message;
  EXPECT_NE(high.message.find("at most"), std::string::npos) << high.message;
}

TEST(SpecAdmission, GrainsTooSoftAreRefusedWithTheSmallestModulus) {
  const auto with_modulus = [](double e) {
    return spec(R"("grain": {"youngs_modulus": )" + std::to_string(e) +
                R"(, "poisson_ratio": 0.3, "density": 2600},
                   "projectile": {"youngs_modulus": 2e11, "poisson_ratio": 0.3, "density": 7865})");
  };
  const Refusal soft = refusal(with_modulus(1e3));
  ASSERT_EQ(soft.field, "materials.grain.youngs_modulus") << soft.message;
  const double e_min = number_after(soft.message, "at least ");
  ASSERT_TRUE(e_min > 1e3 && e_min < 1e8) << soft.message;
  EXPECT_EQ(refusal(with_modulus(1.03 * e_min)).field, "<accepted>");
  EXPECT_EQ(refusal(with_modulus(0.95 * e_min)).field, "materials.grain.youngs_modulus");
}

// At the limit the overlap check binds, its closed form holds: the Hertz peak overlap of two
// smallest grains meeting at V_p, (15 m_c v² / (16 E_c √r_c))^{2/5}, is max_overlap_fraction r.
TEST(SpecAdmission, TheOverlapLimitIsTheHertzPeakOverlap) {
  const SceneConfig scene = scene_from_json(spec());
  const double r = 0.001, m = 2600 * 4.0 / 3.0 * M_PI * r * r * r;
  const double e_c = 1.0 / (2.0 * (1 - 0.09) / 1e8);  // two grains of E = 1e8, ν = 0.3
  const double v_limit =
      std::sqrt(std::pow(0.4 * r, 2.5) * 16 * e_c * std::sqrt(r / 2) / (15 * m / 2));
  EXPECT_NEAR(impact_feasibility(scene, 0.999 * v_limit).overlap_ratio, 0.4, 0.001);
  EXPECT_TRUE(impact_feasibility(scene, 0.99 * v_limit).overlap_ok);
  EXPECT_FALSE(impact_feasibility(scene, 1.01 * v_limit).overlap_ok);
}

// Every refusal's message starts with its field's path and ": ", the path is one of the spec's
// (snake_case, [i] for list items), and nothing is read loosely.
TEST(SpecAdmission, MessagesStartWithTheFieldAndNothingIsReadLoosely) {
  const std::regex path(R"(^[a-z_]+(\[\d+\])?(\.[a-z_]+(\[\d+\])?)*$)");
  const std::pair<std::string, std::string> cases[] = {
      {R"({"name": 123})", "name"},
      {spec(kMaterials, R"("diameter": 0.015, "drop_height": "high")"), "projectile.drop_height"},
      {spec(kMaterials, R"("diameter": 0.015, "drop_height": 0.1, "drop_height": 0.2)"),
       "projectile.drop_height"},
      {spec(kMaterials, R"("diameter": 0.015, "dropHeight": 0.1, "drop_height": 0.2)"),
       "projectile.drop_height"},
      {spec(kMaterials, R"("diameter": 0.015, "diamter": 0.1)"), "projectile.diamter"},
      {spec(kMaterials, kProjectile, R"(, "bed": {"trim": "yes"})"), "bed.trim"},
      {spec(kMaterials, kProjectile, R"(, "bed": {"trim": 1})"), "bed.trim"},
      {spec(kMaterials, kProjectile, R"(, "bed": {"seed": -1})"), "bed.seed"},
      {spec(kMaterials, kProjectile, R"(, "bed": {"seed": 1.5})"), "bed.seed"},
      {spec(kMaterials, kProjectile, R"(, "bed": {"seed": 18446744073709551616})"), "bed.seed"},
      {spec(kMaterials, kProjectile, R"(, "bed": 5)"), "bed"},
      {spec(kMaterials, kProjectile, R"(, "size_distribution": {"diameter": 0.002})"),
       "size_distribution"},
      {spec(kMaterials, kProjectile, R"(, "total_count": "many")"), "total_count"},
      {spec(kMaterials, kProjectile, R"(, "outputs": {"field_interval": [1]})"),
       "outputs.field_interval"},
      {R"({"size_distribution": [{"diameter": 0.002, "count": 3}, {"diameter": true}]})",
       "size_distribution[1].diameter"},
      {R"({"Name": "x"})", "Name"},
  };
  for (const auto& [json, field] : cases) {
    const Refusal r = refusal(json);
    EXPECT_EQ(r.field, field) << json << "\n -> " << r.message;
    EXPECT_EQ(r.message.rfind(r.field + ": ", 0), 0u) << r.message;
    if (r.field != "Name" && r.field != "projectile.diamter") {
      EXPECT_TRUE(std::regex_match(r.field, path)) << r.field;
    }
  }
  // What the JSON mapping allows stays allowed: int64 as a decimal string, null as absent,
  // lowerCamel names, and the non-finite doubles (then refused by range, naming the field).
  EXPECT_EQ(refusal(spec(kMaterials, kProjectile,
                         R"(, "bed": {"seed": "7", "trim": false, "relaxTime": null})"))
                .field,
            "<accepted>");
  EXPECT_EQ(refusal(spec(kMaterials, R"("diameter": "NaN", "drop_height": 0.1)")).field,
            "projectile.diameter");
}

TEST(SpecAdmission, TextThatIsNotJsonOrNotUtf8IsRefusedWithItsPlace) {
  const std::string not_utf8 = R"({"name": "caf)" + std::string("\xff") + R"("})";
  const std::pair<std::string, std::string> cases[] = {
      {"{ not json", "line 1, column 3"},
      {"{\"name\": \"a\",\n \"bed\": {\"seed\": 1,}}", "line 2, column"},
      {not_utf8, "not UTF-8"},
      {R"({"name": "\ud800"})", "unpaired surrogate"},
      {R"({"name": "a"} trailing)", "after the spec object"},
      {R"([1, 2])", "must be a JSON object"},
  };
  for (const auto& [json, expected] : cases) {
    const Refusal r = refusal(json);
    EXPECT_EQ(r.field, "") << json;
    EXPECT_EQ(r.message.rfind("not valid JSON at line ", 0), 0u) << r.message;
    EXPECT_NE(r.message.find(expected), std::string::npos) << r.message;
  }
  EXPECT_EQ(refusal(spec(R"("grain": {"youngs_modulus": 1e8, "poisson_ratio": 0.3, "density": 2600},
                            "projectile": {"youngs_modulus": 2e11, "poisson_ratio": 0.3, "density": 7865})",
                         R"("diameter": 0.015, "drop_height": 0.1)", R"(, "bed": {"seed": 2})"))
                .field,
            "<accepted>");
  EXPECT_EQ(scene_from_json(R"({"name": "caf\u00e9 \u2013 ok", )" + spec().substr(22)).name,
            "caf\xc3\xa9 \xe2\x80\x93 ok");
}

}  // namespace
}  // namespace crater
