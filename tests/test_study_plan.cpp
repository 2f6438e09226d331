// Studies without a daemon: expansion of axes (grid, zip, case axes) and replicas (seeds,
// impact points) into member specs, admission of every member with the refused field traced
// to its axis, the study's cost against the limits, and the table's statistics.
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "crater/spec/spec_adapter.hpp"
#include "server/studies/study_admission.hpp"
#include "server/studies/study_table.hpp"

namespace craterd {
namespace {

namespace fs = std::filesystem;
using crater::v1::StudyDefinition;

std::string TinyJson() {
  std::ifstream file(fs::path(CRATER_SOURCE_DIR) / "deploy/scenes/tiny.json");
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

// A study file: {"base": tiny.json, ...rest}.
StudyDefinition Study(const std::string& rest) {
  StudyDefinition study;
  const std::string json = "{\"base\": " + TinyJson() + (rest.empty() ? "" : ", " + rest) + "}";
  const auto status = google::protobuf::util::JsonStringToMessage(json, &study);
  EXPECT_TRUE(status.ok()) << status.ToString();
  return study;
}

StudyLimits Limits(int max_members = 100) {
  return {"alice", max_members, 2'000'000, 1e15, 256 * 1024};
}

std::string Refusal(const StudyDefinition& study, const StudyLimits& limits = Limits()) {
  try {
    AdmitStudy(study, limits);
  } catch (const StudyError& e) {
    return e.what();
  }
  return "<accepted>";
}

const char* kHeightsByFriction = R"("axes": [
    {"path": "projectile.drop_height", "values": [0.02, 0.05]},
    {"path": "bed.settling_friction", "values": [0.1, 0.3]}],
  "replicas": {"impact_points": [{"x": 0, "z": 0}, {"x": 0.004, "z": -0.002}]})";

TEST(StudyPlan, GridOfTwoAxesTimesImpactPointsSharesOneBedPerPacking) {
  const AdmittedStudy s = AdmitStudy(Study(kHeightsByFriction), Limits());
  ASSERT_EQ(s.members.size(), 8u);
  EXPECT_EQ(s.points, 4);
  EXPECT_EQ(s.replicas, 2);
  EXPECT_EQ(s.axis_names,
            (std::vector<std::string>{"projectile.drop_height", "bed.settling_friction"}));
  EXPECT_EQ(s.bed_hashes.size(), 2u);  // impact points and heights share the bed of each friction
  // Point-major, the last axis fastest; replicas innermost.
  const double heights[] = {0.02, 0.02, 0.05, 0.05};
  const double frictions[] = {0.1, 0.3, 0.1, 0.3};
  for (std::size_t i = 0; i < s.members.size(); ++i) {
    const auto scene = crater::scene_from_json(s.members[i].plan.spec_json);
    const std::size_t p = i / 2;
    EXPECT_EQ(s.members[i].plan.point, static_cast<int>(p));
    EXPECT_EQ(s.members[i].plan.replica, static_cast<int>(i % 2));
    EXPECT_EQ(scene.projectile.drop_height, heights[p]) << i;
    EXPECT_EQ(scene.bed.settling_friction, frictions[p]) << i;
    EXPECT_EQ(s.members[i].impact_x, i % 2 ? 0.004 : 0.0) << i;
    EXPECT_EQ(s.members[i].impact_z, i % 2 ? -0.002 : 0.0) << i;
    EXPECT_EQ(s.members[i].bed_hash, s.bed_hashes[p % 2]) << i;
    EXPECT_EQ(scene.bed.seed, 7u);  // tiny's
  }
  EXPECT_EQ(s.members[7].plan.parameters.at("projectile.drop_height"), "0.05");
  EXPECT_EQ(s.members[7].plan.parameters.at("bed.settling_friction"), "0.3");
}

TEST(StudyPlan, SeedsAreIndependentBedsAndCountStartsAtTheBaseSeed) {
  const AdmittedStudy seeds = AdmitStudy(Study(R"("replicas": {"seeds": [3, 4, 5]})"), Limits());
  ASSERT_EQ(seeds.members.size(), 3u);
  EXPECT_EQ(seeds.bed_hashes.size(), 3u);
  EXPECT_EQ(seeds.members[2].seed, 5u);
  const AdmittedStudy counted = AdmitStudy(Study(R"("replicas": {"count": 2})"), Limits());
  ASSERT_EQ(counted.members.size(), 2u);
  EXPECT_EQ(counted.members[0].seed, 7u);
  EXPECT_EQ(counted.members[1].seed, 8u);
}

TEST(StudyPlan, ZippedAxesAdvanceTogether) {
  const AdmittedStudy s = AdmitStudy(Study(R"("axes": [
      {"path": "projectile.drop_height", "values": [0.02, 0.03, 0.04], "zip": "hv"},
      {"path": "projectile.spin.y", "values": [0, 10, 20], "zip": "hv"}])"),
                                     Limits());
  ASSERT_EQ(s.members.size(), 3u);
  const auto last = crater::scene_from_json(s.members[2].plan.spec_json);
  EXPECT_EQ(last.projectile.drop_height, 0.04);
  EXPECT_EQ(last.projectile.spin.y(), 20.0);
  EXPECT_NE(Refusal(Study(R"("axes": [
      {"path": "projectile.drop_height", "values": [0.02, 0.03], "zip": "hv"},
      {"path": "projectile.spin.y", "values": [0, 10, 20], "zip": "hv"}])"))
                .find("study.axes[1].zip: \"hv\" pairs 3 values with 2"),
            std::string::npos);
}

TEST(StudyPlan, CaseAxisSetsSeveralFieldsAndLabelsTheRow) {
  const AdmittedStudy s = AdmitStudy(Study(R"("axes": [{"name": "friction", "cases": [
      {"label": "all on", "set": {}},
      {"label": "frictionless", "set": {"coefficients.grain_grain.friction": 0,
                                        "coefficients.grain_grain.rollingFriction": 0,
                                        "coefficients.grain_wall.friction": 0}}]}])"),
                                     Limits());
  ASSERT_EQ(s.members.size(), 2u);
  EXPECT_EQ(s.members[1].plan.parameters.at("friction"), "frictionless");
  const auto on = crater::scene_from_json(s.members[0].plan.spec_json);
  const auto off = crater::scene_from_json(s.members[1].plan.spec_json);
  EXPECT_EQ(on.grain_grain.friction, 0.52);
  EXPECT_EQ(off.grain_grain.friction, 0.0);
  EXPECT_EQ(off.grain_grain.rolling_friction,
            0.0);  // the lowerCamel path replaced tiny's snake_case key
  EXPECT_EQ(off.grain_wall.friction, 0.0);
  EXPECT_EQ(off.grain_projectile.friction, 0.5);
}

TEST(StudyPlan, BadStudiesAreRefusedNamingTheField) {
  EXPECT_EQ(Refusal(Study(R"("axes": [{"path": "projectile.drop_hieght", "values": [0.1]}])")),
            "study.axes[0].path: \"projectile.drop_hieght\" names no SceneSpec field: "
            "crater.v1.Projectile has no "
            "field \"drop_hieght\" (did you mean drop_height?)");
  EXPECT_EQ(Refusal(Study(R"("axes": [{"path": "projectile.drop_height", "values": []}])")),
            "study.axes[0]: is empty (an axis needs at least one value or case)");
  const std::string range =
      Refusal(Study(R"("axes": [{"path": "projectile.drop_height", "values": [0.05, -1]}])"));
  EXPECT_EQ(
      range.rfind("study.axes[0] (projectile.drop_height) value -1 for projectile.drop_height: "
                  "projectile.drop_height: must be in [0, ",
                  0),
      0u)
      << range;
  const std::string too_many = Refusal(Study(kHeightsByFriction), Limits(7));
  EXPECT_EQ(too_many,
            "study: 8 members (4 points x 2 replicas) exceed the limit of 7 members per study");
  const std::string point =
      Refusal(Study(R"("replicas": {"impact_points": [{"x": 0}, {"x": 0.02}]})"));
  EXPECT_EQ(
      point.rfind("study.replicas.impact_points[1]: projectile.impact_point: must lie at most", 0),
      0u)
      << point;
  EXPECT_EQ(Refusal(StudyDefinition()),
            "study.base: required (the SceneSpec every member starts from)");
}

TEST(StudyPlan, CostCountsEachBedOnceAndIsHeldAgainstTheLimit) {
  const AdmittedStudy s = AdmitStudy(Study(kHeightsByFriction), Limits());
  StudyLimits tight = Limits();
  tight.max_grain_steps = s.grain_steps * 0.99;
  const std::string refused = Refusal(Study(kHeightsByFriction), tight);
  EXPECT_EQ(refused.rfind("study: its estimated cost of ", 0), 0u) << refused;
  EXPECT_NE(refused.find("(8 members, 2 beds)"), std::string::npos) << refused;
}

TEST(StudyPlan, EveryDeployedStudyIsAdmitted) {
  std::map<std::string, std::pair<std::size_t, std::size_t>> expected = {
      {"tiny_height_packing.json", {8, 2}},    // 2 heights x 2 packings x 2 points: 2 beds
      {"paper_friction_cases.json", {72, 8}},  // 3 heights x 4 cases x 2 seeds x 3 points
      // The reproduction (deploy/validation/make_studies.py): 6 replicas = 3 seeds x 2 points.
      {"validation_height_packing.json", {96, 6}},  // 2 packings x 8 heights: 2 x 3 beds
      {"validation_spin.json", {48, 3}},            // 8 spins on the loosest beds
      {"validation_friction.json", {48, 6}},    // 4 heights x 2 cases: 2 coefficient sets x 3 beds
      {"validation_projectile.json", {42, 3}},  // 7 projectiles on the loosest beds
      {"validation_scale.json", {6, 3}},
      // The grain-size ladder (deploy/ladder/make_studies.py): 2 packings per height, beds shared
      // by a rung's two studies; 3 seeds x 2 points at k = 2 and 1.5, 2 seeds x 1 point at k = 1.
      {"ladder_k2_h0.1.json", {12, 6}},
      {"ladder_k2_h0.01_1.json", {24, 6}},
      {"ladder_k1.5_h0.1.json", {12, 6}},
      {"ladder_k1.5_h0.01_1.json", {24, 6}},
      {"ladder_k1_h0.1.json", {4, 4}},
      {"ladder_k1_h0.01_1.json", {8, 4}},
      // The k = 1 rung's first member with its bed made the slow way (issue 29): 1 member, 1 bed.
      {"ladder_k1_slow_bed_twin.json", {1, 1}},
      // The trim-rule A/B (issue 27): 6 pours, each trimmed 3 ways, one impact each.
      {"trim_rule_ab.json", {18, 18}}};
  for (const auto& entry : fs::directory_iterator(fs::path(CRATER_SOURCE_DIR) / "deploy/studies")) {
    std::ifstream file(entry.path());
    std::ostringstream text;
    text << file.rdbuf();
    StudyDefinition study;
    ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(text.str(), &study).ok())
        << entry.path();
    const AdmittedStudy s = AdmitStudy(study, Limits());
    const auto name = entry.path().filename().string();
    ASSERT_TRUE(expected.count(name)) << name;
    EXPECT_EQ(s.members.size(), expected[name].first) << name;
    EXPECT_EQ(s.bed_hashes.size(), expected[name].second) << name;
  }
}

TEST(StudyTable, PointsAggregateTheirSucceededRuns) {
  crater::v1::Study study;
  study.set_points(2);
  std::vector<MemberRecord> members(5);
  const double depth[] = {0.010, 0.012, 0.017, 0.020, 0.0};
  for (int i = 0; i < 5; ++i) {
    members[i].member.set_index(i);
    members[i].member.set_point(i < 3 ? 0 : 1);
    members[i].member.set_state(i == 4 ? crater::v1::FAILED : crater::v1::SUCCEEDED);
    if (i != 4) {
      members[i].summary.emplace();
      members[i].summary->set_penetration_depth_m(depth[i]);
      members[i].summary->set_steps(100 * (i + 1));
    }
  }
  const auto table = BuildStudyTable(study, members);
  ASSERT_EQ(table.runs_size(), 5);
  ASSERT_EQ(table.points_size(), 2);
  EXPECT_TRUE(table.complete());
  const auto& p0 = table.points(0).observables().at("penetration_depth_m");
  EXPECT_EQ(p0.n(), 3);
  EXPECT_NEAR(p0.mean(), 0.013, 1e-15);
  // Deviations -3, -1, +4 mm: sd = sqrt(26/2) mm, se = sd / sqrt(3).
  EXPECT_NEAR(p0.sd(), std::sqrt(13.0) * 1e-3, 1e-15);
  EXPECT_NEAR(p0.se(), std::sqrt(13.0 / 3.0) * 1e-3, 1e-15);
  const auto& p1 = table.points(1).observables().at("penetration_depth_m");
  EXPECT_EQ(p1.n(), 1);  // the failed run does not count
  EXPECT_EQ(p1.mean(), 0.020);
  EXPECT_EQ(p1.sd(), 0.0);
  EXPECT_EQ(table.points(0).observables().at("steps").mean(), 200.0);
}

}  // namespace
}  // namespace craterd
