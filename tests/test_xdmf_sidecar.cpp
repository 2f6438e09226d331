// The XDMF sidecar: every reference points to an existing dataset of the .h5 by base name,
// its views are the frames of the H5MD series, and h5dump reads the file.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/wait.h>

#include <cstdlib>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "crater/io/h5md_writer.hpp"
#include "crater/io/xdmf_writer.hpp"
#include "h5md_test_support.hpp"

namespace {

using namespace crater::io_testing;

TEST_F(IoTest, XdmfReferencesExistingDatasetsByBaseName) {
  crater::io::write_result_h5md(dir_ / "result.h5", make_result());
  const std::string xmf = slurp(dir_ / "result.xmf");
  EXPECT_NE(xmf.find("<Xdmf Version=\"3.0\""), std::string::npos);
  EXPECT_EQ(count_of(xmf, "<Grid "), count_of(xmf, "</Grid>"));
  EXPECT_EQ(count_of(xmf, "<DataItem "), count_of(xmf, "</DataItem>"));
  EXPECT_EQ(count_of(xmf, "<Attribute "), count_of(xmf, "</Attribute>"));
  EXPECT_EQ(count_of(xmf, "CollectionType=\"Temporal\""), 2u);
  // Grains at t = 0, 0.01, 0.02 and slices at t = 0, 0.005, 0.01: each collection lists all
  // four times, holding its latest frame.
  EXPECT_EQ(count_of(xmf, "TopologyType=\"Polyvertex\""), 4u);
  EXPECT_EQ(count_of(xmf, "TopologyType=\"3DRectMesh\""), 4u);
  EXPECT_EQ(count_of(xmf, "<Attribute Name=\"theta\""), 4u);
  for (const char* time : {"0", "0.005", "0.01", "0.02"}) {
    EXPECT_EQ(count_of(xmf, std::string("<Time Value=\"") + time + "\"/>"), 2u) << time;
  }
  EXPECT_EQ(xmf.find(dir_.string()), std::string::npos) << "no absolute paths";

  Hdf5Handle file = open_file(dir_ / "result.h5");
  const std::regex reference(R"(Format="HDF">([^<:]+):([^<]+)</DataItem>)");
  std::vector<std::string> references;
  for (auto it = std::sregex_iterator(xmf.begin(), xmf.end(), reference);
       it != std::sregex_iterator(); ++it) {
    EXPECT_EQ((*it)[1].str(), "result.h5");
    references.push_back((*it)[2].str());
  }
  const std::set<std::string> datasets(references.begin(), references.end());
  EXPECT_EQ(references.size(), 4u * 5u + 4u * 2u);
  EXPECT_EQ(datasets.size(), 1u + 2u * kFrames + 2u + 2u * kFrames);
  for (const std::string& path : datasets) {
    EXPECT_TRUE(exists(file.get(), path)) << path;
  }
  EXPECT_EQ(read_i64(file.get(), "/xdmf/grains/index"), (std::vector<std::int64_t>{0, 1, 2, 3, 4}));
  // Grains at t = 0.005 hold frame 0; slices at t = 0.02 hold frame 2.
  EXPECT_EQ(count_of(xmf, "result.h5:/xdmf/grains/frame_0/position<"), 2u);
  EXPECT_EQ(count_of(xmf, "result.h5:/xdmf/granular_temperature/frame_2/theta<"), 2u);
}

TEST_F(IoTest, XdmfViewsAreTheFramesOfTheH5mdSeries) {
  crater::io::write_result_h5md(dir_ / "result.h5", make_result());
  Hdf5Handle file = open_file(dir_ / "result.h5");
  const hid_t f = file.get();
  const std::vector<double> position = read_f64(f, "/particles/bed/position/value");
  const std::vector<double> velocity = read_f64(f, "/particles/bed/velocity/value");
  const std::vector<double> theta = read_f64(f, "/observables/granular_temperature_slice/value");
  const std::vector<int> counts =
      read_i32(f, "/observables/granular_temperature_slice/grain_count");
  auto slice = [](const auto& all, std::size_t frame, std::size_t size) {
    return std::vector(all.begin() + static_cast<long>(frame * size),
                       all.begin() + static_cast<long>((frame + 1) * size));
  };
  for (std::size_t k = 0; k < kFrames; ++k) {
    SCOPED_TRACE(k);
    const std::string grains = "/xdmf/grains/frame_" + std::to_string(k);
    const std::string slices = "/xdmf/granular_temperature/frame_" + std::to_string(k);
    EXPECT_EQ(dims_of(f, grains + "/position"), (Dims{kGrains, 3}));
    EXPECT_EQ(read_f64(f, grains + "/position"), slice(position, k, 3 * kGrains));
    EXPECT_EQ(read_f64(f, grains + "/velocity"), slice(velocity, k, 3 * kGrains));
    EXPECT_EQ(dims_of(f, slices + "/theta"), (Dims{3, 4}));
    EXPECT_EQ(read_f64(f, slices + "/theta"), slice(theta, k, 12));
    EXPECT_EQ(read_i32(f, slices + "/grain_count"), slice(counts, k, 12));
  }
}

TEST_F(IoTest, H5dumpReadsTheResult) {
  if (!fs::exists("/usr/bin/h5dump")) GTEST_SKIP() << "h5dump not installed";
  crater::io::write_result_h5md(dir_ / "result.h5", make_result());
  const std::string command =
      "/usr/bin/h5dump -H '" + (dir_ / "result.h5").string() + "' > /dev/null 2>&1";
  const int status = std::system(command.c_str());
  ASSERT_NE(status, -1);
  EXPECT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
