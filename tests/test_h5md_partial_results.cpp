// Results that do not fit together: frames with another grain count, inconsistent parts, an
// empty result, rewriting, a missing directory. The file stays valid and says what it left out.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "crater/io/h5md_writer.hpp"
#include "h5md_test_support.hpp"

namespace {

using namespace crater::io_testing;

TEST_F(IoTest, FramesWithAnotherGrainCountAreSkippedWithAWarning) {
  crater::RunResult result = make_result();
  result.snapshots.insert(result.snapshots.begin() + 1, make_snapshot(7, {10, 11, 12, 13}));
  crater::io::write_result_h5md(dir_ / "result.h5", result);
  Hdf5Handle file = open_file(dir_ / "result.h5");
  const hid_t f = file.get();
  EXPECT_EQ(dims_of(f, "/particles/bed/position/value"), (Dims{kFrames, kGrains, 3}));
  EXPECT_EQ(read_i64(f, "/particles/bed/position/step"),
            (std::vector<std::int64_t>{0, 1000, 2000}));
  const std::string warning = attribute_string(f, "/particles/bed", "warning");
  EXPECT_NE(warning.find("snapshot 1 (step 7000) has 4 grains"), std::string::npos) << warning;
  const std::vector<std::string> warnings = read_strings(f, "/parameters/warnings");
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_EQ(warnings[1], warning);
  const std::string xmf = slurp(dir_ / "result.xmf");
  EXPECT_EQ(count_of(xmf, "TopologyType=\"Polyvertex\""), 4u);  // 3 frames + 1 held
  EXPECT_EQ(xmf.find("/xdmf/grains/frame_3/"), std::string::npos);
  EXPECT_EQ(xmf.find("<Time Value=\"0.07\"/>"), std::string::npos);
}

TEST_F(IoTest, InconsistentPartsAreLeftOutWithWarnings) {
  crater::RunResult result = make_result();
  result.kinematics.velocity.pop_back();
  result.temperature.grain_count.pop_back();
  result.height_maps.final.clear();
  crater::io::write_result_h5md(dir_ / "result.h5", result);
  Hdf5Handle file = open_file(dir_ / "result.h5");
  const hid_t f = file.get();
  EXPECT_FALSE(exists(f, "/observables/projectile"));
  EXPECT_TRUE(exists(f, "/observables/granular_temperature_slice/value"));
  EXPECT_FALSE(exists(f, "/observables/granular_temperature_slice/grain_count"));
  EXPECT_TRUE(exists(f, "/observables/height_map/initial"));
  EXPECT_FALSE(exists(f, "/observables/height_map/final"));
  const std::vector<std::string> warnings = read_strings(f, "/parameters/warnings");
  ASSERT_EQ(warnings.size(), 4u);
  EXPECT_NE(warnings[1].find("observables/projectile"), std::string::npos) << warnings[1];
  EXPECT_NE(warnings[2].find("grain_count"), std::string::npos) << warnings[2];
  EXPECT_NE(warnings[3].find("height_map/final: 0 values for a 4 x 3 grid"), std::string::npos)
      << warnings[3];
  const std::string xmf = slurp(dir_ / "result.xmf");
  EXPECT_EQ(xmf.find("grain_count"), std::string::npos);
  EXPECT_NE(xmf.find("theta"), std::string::npos);
}

TEST_F(IoTest, EmptyResultStillWritesAValidFile) {
  crater::io::write_result_h5md(dir_ / "result.h5", crater::RunResult{});
  Hdf5Handle file = open_file(dir_ / "result.h5");
  const hid_t f = file.get();
  EXPECT_FALSE(exists(f, "/particles"));
  EXPECT_EQ(dims_of(f, "/observables/projectile/position/value"), (Dims{0, 3}));
  EXPECT_EQ(dims_of(f, "/observables/granular_temperature_slice/value"), (Dims{0, 0, 0}));
  EXPECT_EQ(read_strings(f, "/parameters/warnings"), std::vector<std::string>{});
  EXPECT_FALSE(exists(f, "/xdmf"));
  const std::string xmf = slurp(dir_ / "result.xmf");
  EXPECT_EQ(count_of(xmf, "<Grid "), 0u);
  EXPECT_NE(xmf.find("<Domain>"), std::string::npos);
}

TEST_F(IoTest, RewritingReplacesTheResult) {
  crater::RunResult result = make_result();
  crater::io::write_result_h5md(dir_ / "result.h5", result);
  result.observables.impact_speed = 2.5;
  crater::io::write_result_h5md(dir_ / "result.h5", result);
  Hdf5Handle file = open_file(dir_ / "result.h5");
  EXPECT_EQ(read_f64(file.get(), "/observables/summary/impact_speed_m_s"), std::vector<double>{2.5});
  EXPECT_EQ(directory_listing(dir_), (std::set<std::string>{"result.h5", "result.xmf"}));
}

TEST_F(IoTest, WritingIntoAMissingDirectoryThrowsAndLeavesNothing) {
  const fs::path missing = dir_ / "no-such-dir" / "result.h5";
  try {
    crater::io::write_result_h5md(missing, make_result());
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find(missing.string()), std::string::npos) << error.what();
  }
  EXPECT_FALSE(fs::exists(dir_ / "no-such-dir"));
  EXPECT_TRUE(directory_listing(dir_).empty());
}

}  // namespace
