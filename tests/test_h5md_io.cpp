// Result files (H5MD + XDMF) and prepared-bed files, read back with the plain HDF5 C API.
// This binary never calls MPI_Init: it also checks that the parallel HDF5 build works with
// the default serial file access on its own.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "crater/io/bed_file.hpp"
#include "crater/io/h5md_writer.hpp"
#include "crater/io/hdf5_handle.hpp"
#include "crater/io/xdmf_writer.hpp"
#include "crater/prepared_bed.hpp"
#include "crater/run_result.hpp"

namespace {

namespace fs = std::filesystem;
using crater::Vec3;
using crater::io::Hdf5Handle;
using Dims = std::vector<hsize_t>;

// ---- HDF5 read-back helpers (independent of the code under test) ------------------------

Hdf5Handle open_file(const fs::path& path) {
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) throw std::runtime_error("cannot open " + path.string());
  return Hdf5Handle(id, H5Fclose);
}

bool exists(hid_t file, const std::string& path) {
  for (std::size_t end = path.find('/', 1);; end = path.find('/', end + 1)) {
    if (H5Lexists(file, path.substr(0, end).c_str(), H5P_DEFAULT) <= 0) return false;
    if (end == std::string::npos) return true;
  }
}

Hdf5Handle open_dataset(hid_t file, const std::string& path) {
  const hid_t id = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  if (id < 0) throw std::runtime_error("no dataset " + path);
  return Hdf5Handle(id, H5Dclose);
}

Dims dims_of(hid_t file, const std::string& path) {
  Hdf5Handle dataset = open_dataset(file, path);
  Hdf5Handle space(H5Dget_space(dataset.get()), H5Sclose);
  Dims dims(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space.get())));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return dims;
}

template <class T>
std::vector<T> read(hid_t file, const std::string& path, hid_t memory_type) {
  Hdf5Handle dataset = open_dataset(file, path);
  Hdf5Handle space(H5Dget_space(dataset.get()), H5Sclose);
  std::vector<T> values(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get())));
  if (!values.empty() &&
      H5Dread(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0) {
    throw std::runtime_error("cannot read " + path);
  }
  return values;
}

std::vector<double> read_f64(hid_t file, const std::string& path) {
  return read<double>(file, path, H5T_NATIVE_DOUBLE);
}
std::vector<std::int64_t> read_i64(hid_t file, const std::string& path) {
  return read<std::int64_t>(file, path, H5T_NATIVE_INT64);
}
std::vector<int> read_i32(hid_t file, const std::string& path) {
  return read<int>(file, path, H5T_NATIVE_INT);
}

H5T_class_t file_type_class(hid_t file, const std::string& path) {
  Hdf5Handle dataset = open_dataset(file, path);
  Hdf5Handle type(H5Dget_type(dataset.get()), H5Tclose);
  return H5Tget_class(type.get());
}

Hdf5Handle open_attribute(hid_t file, const std::string& object, const std::string& name) {
  const hid_t id = H5Aopen_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
  if (id < 0) throw std::runtime_error("no attribute " + name + " on " + object);
  return Hdf5Handle(id, H5Aclose);
}

// String attribute(s), fixed or variable length; `variable` reports which it was.
std::vector<std::string> attribute_strings(hid_t file, const std::string& object,
                                           const std::string& name, bool* variable = nullptr) {
  Hdf5Handle attribute = open_attribute(file, object, name);
  Hdf5Handle type(H5Aget_type(attribute.get()), H5Tclose);
  Hdf5Handle space(H5Aget_space(attribute.get()), H5Sclose);
  const auto n = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get()));
  if (H5Tget_class(type.get()) != H5T_STRING) throw std::runtime_error(name + " not a string");
  const bool is_variable = H5Tis_variable_str(type.get()) > 0;
  if (variable != nullptr) *variable = is_variable;
  std::vector<std::string> values;
  if (is_variable) {
    std::vector<char*> pointers(n, nullptr);
    H5Aread(attribute.get(), type.get(), pointers.data());
    for (char* p : pointers) values.emplace_back(p);
    H5Dvlen_reclaim(type.get(), space.get(), H5P_DEFAULT, pointers.data());
  } else {
    const std::size_t width = H5Tget_size(type.get());
    std::vector<char> buffer(n * width, '\0');
    H5Aread(attribute.get(), type.get(), buffer.data());
    for (std::size_t i = 0; i < n; ++i) {
      const char* begin = buffer.data() + i * width;
      values.emplace_back(begin, std::find(begin, begin + width, '\0'));
    }
  }
  return values;
}

std::string attribute_string(hid_t file, const std::string& object, const std::string& name,
                             bool* variable = nullptr) {
  const std::vector<std::string> values = attribute_strings(file, object, name, variable);
  if (values.size() != 1) throw std::runtime_error(name + " is not one string");
  return values.front();
}

template <class T>
std::vector<T> attribute_numbers(hid_t file, const std::string& object, const std::string& name,
                                 hid_t memory_type) {
  Hdf5Handle attribute = open_attribute(file, object, name);
  Hdf5Handle space(H5Aget_space(attribute.get()), H5Sclose);
  std::vector<T> values(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get())));
  H5Aread(attribute.get(), memory_type, values.data());
  return values;
}

std::vector<std::string> read_strings(hid_t file, const std::string& path) {
  Hdf5Handle dataset = open_dataset(file, path);
  Hdf5Handle type(H5Dget_type(dataset.get()), H5Tclose);
  Hdf5Handle space(H5Dget_space(dataset.get()), H5Sclose);
  const auto n = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get()));
  std::vector<char*> pointers(n, nullptr);
  if (n > 0) H5Dread(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, pointers.data());
  std::vector<std::string> values(pointers.begin(), pointers.end());
  if (n > 0) H5Dvlen_reclaim(type.get(), space.get(), H5P_DEFAULT, pointers.data());
  return values;
}

std::string unit_of(hid_t file, const std::string& path) {
  bool variable = false;
  const std::string unit = attribute_string(file, path, "unit", &variable);
  EXPECT_TRUE(variable) << "H5MD units are variable-length strings: " << path;
  return unit;
}

bool has_attribute(hid_t file, const std::string& object, const std::string& name) {
  return H5Aexists_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT) > 0;
}

haddr_t object_address(hid_t file, const std::string& path) {
  H5O_info_t info;
  H5Oget_info_by_name2(file, path.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT);
  return info.addr;
}

std::vector<double> flat(const std::vector<Vec3>& vectors) {
  std::vector<double> out;
  for (const Vec3& v : vectors) out.insert(out.end(), {v.x(), v.y(), v.z()});
  return out;
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::size_t count_of(const std::string& text, const std::string& needle) {
  std::size_t count = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos;
       at = text.find(needle, at + needle.size())) {
    ++count;
  }
  return count;
}

std::set<std::string> directory_listing(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.insert(entry.path().filename());
  return names;
}

// ---- synthetic data ---------------------------------------------------------------------

constexpr int kGrains = 5;
constexpr int kFrames = 3;
constexpr int kSamples = 10;

Vec3 grain_position(int frame, std::int64_t id) {
  return Vec3(0.001 * static_cast<double>(id) + frame, 0.002 * static_cast<double>(id),
              -0.003 * static_cast<double>(id) + 0.1 * frame);
}
Vec3 grain_velocity(int frame, std::int64_t id) {
  return Vec3(-0.5 * static_cast<double>(id), 0.25 * frame, 1.0 / (1.0 + static_cast<double>(id)));
}
double grain_radius(std::int64_t id) { return 0.001 + 0.0001 * static_cast<double>(id); }

crater::ParticleSnapshot make_snapshot(int frame, const std::vector<std::int64_t>& ids) {
  crater::ParticleSnapshot s;
  s.step = 1000 * frame;
  s.time = 0.01 * frame;
  for (std::int64_t id : ids) {
    s.id.push_back(id);
    s.position.push_back(grain_position(frame, id));
    s.velocity.push_back(grain_velocity(frame, id));
    s.radius.push_back(grain_radius(id));
  }
  return s;
}

const std::vector<std::int64_t> kIds{10, 11, 12, 13, 14};

crater::RunResult make_result() {
  crater::RunResult r;
  r.engine_version = "0.1.0-test";
  r.spec_json = "{\"name\": \"unit \\u00e9\", \"bed\": {\"grains\": 5}}";
  r.packing_fraction = 0.61;
  r.bed_height = 0.05;
  r.container_diameter = 0.125;
  r.projectile_diameter = 0.015;
  r.projectile_mass = 0.0138;
  r.warnings = {"target packing fraction missed by 0.02"};
  // The middle frame lists the grains in another order (as after a spatial sort); the file
  // stores every frame in the first frame's order.
  r.snapshots.push_back(make_snapshot(0, kIds));
  r.snapshots.push_back(make_snapshot(1, {13, 10, 14, 12, 11}));
  r.snapshots.push_back(make_snapshot(2, kIds));

  crater::KinematicsSeries& k = r.kinematics;
  for (int i = 0; i < kSamples; ++i) {
    const double t = 1e-5 * i;
    k.step.push_back(100 * i);
    k.time.push_back(t);
    k.position.emplace_back(0.0, 0.0075 - 0.001 * i, 1e-6 * i);
    k.velocity.emplace_back(0.01 * i, -4.0 + 0.3 * i, 0.0);
    k.acceleration.emplace_back(0.0, 3000.0 - 10.0 * i, -0.5);
    k.angular_velocity.emplace_back(0.0, 0.0, 100.0 + i);
    k.contact_force.emplace_back(0.1 * i, 40.0 + i, -0.2 * i);
  }

  crater::TemperatureSlices& t = r.temperature;
  t.grid = {4, 3, -0.02, -0.015, 0.01};
  t.plane_z = 0.0005;
  for (int f = 0; f < kFrames; ++f) {
    t.step.push_back(500 * f);
    t.time.push_back(0.005 * f);
    std::vector<double> theta;
    std::vector<int> count;
    for (int j = 0; j < t.grid.ny; ++j) {
      for (int i = 0; i < t.grid.nx; ++i) {
        theta.push_back(f + 0.1 * i + 0.01 * j);
        count.push_back(f + i + 10 * j);
      }
    }
    t.theta.push_back(theta);
    t.grain_count.push_back(count);
  }

  crater::HeightMaps& h = r.height_maps;
  h.grid = {4, 3, -0.02, -0.02, 0.01};
  for (int c = 0; c < 12; ++c) {
    h.initial.push_back(c == 5 ? std::numeric_limits<double>::quiet_NaN() : 1e-4 * c);
    h.final.push_back(-0.001 * c);
  }
  r.crater_profile.radius = {0.001, 0.003, 0.005};
  r.crater_profile.height_change = {-0.004, -0.001, 0.0005};

  crater::ImpactObservables& o = r.observables;
  o.impact_speed = 1.4;
  o.penetration_depth = 0.012;
  o.max_depth = 0.0125;
  o.crater_diameter = 0.061;
  o.crater_diameter_zero = 0.052;
  o.stopping_time = 0.021;
  o.stopping_time_90 = 0.015;
  o.rest_time = 0.03;
  o.rebound = 0.0005;
  o.peak_acceleration_g = 31.5;
  o.revolution_angle = Vec3(0.0, 0.1, 2.5);
  o.revolution_angle_total = 2.6;
  o.came_to_rest = true;

  crater::RunStatistics& s = r.statistics;
  s.grains = kGrains;
  s.steps = 123456;
  s.time_step = 2.5e-7;
  s.simulated_time = 0.0308;
  s.wall_seconds = 12.5;
  s.particle_steps_per_second = 4.9e7;
  s.preparation_wall_seconds = 0.0;
  s.neighbor_rebuilds = 321;
  s.stop_reason = "projectile at rest";
  return r;
}

// A fresh directory per test (tests may run in parallel under ctest).
class IoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(CRATER_BINARY_DIR) / "test-tmp" /
           (std::string("h5md_io_") + info->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  fs::path dir_;
};

// ---- result file ------------------------------------------------------------------------

TEST_F(IoTest, ResultLeavesExactlyTheH5AndXmf) {
  crater::io::write_result_h5md(dir_ / "result.h5", make_result());
  EXPECT_EQ(directory_listing(dir_), (std::set<std::string>{"result.h5", "result.xmf"}));
  EXPECT_EQ(crater::io::xdmf_path_for(dir_ / "result.h5"), dir_ / "result.xmf");
}

TEST_F(IoTest, H5mdMetadata) {
  crater::io::write_result_h5md(dir_ / "result.h5", make_result());
  Hdf5Handle file = open_file(dir_ / "result.h5");
  const hid_t f = file.get();
  EXPECT_EQ(attribute_numbers<int>(f, "/h5md", "version", H5T_NATIVE_INT),
            (std::vector<int>{1, 1}));
  bool variable = true;
  EXPECT_EQ(attribute_string(f, "/h5md/author", "name", &variable), "crater");
  EXPECT_FALSE(variable) << "H5MD metadata strings are fixed-length";
  EXPECT_EQ(attribute_string(f, "/h5md/creator", "name"), "crater");
  EXPECT_EQ(attribute_string(f, "/h5md/creator", "version"), "0.1.0-test");
  EXPECT_EQ(attribute_numbers<int>(f, "/h5md/modules/units", "version", H5T_NATIVE_INT),
            (std::vector<int>{1, 0}));
  EXPECT_EQ(attribute_string(f, "/h5md/modules/units", "system"), "SI");
}

TEST_F(IoTest, ParticlesInFirstFrameOrder) {
  const crater::RunResult result = make_result();
  crater::io::write_result_h5md(dir_ / "result.h5", result);
  Hdf5Handle file = open_file(dir_ / "result.h5");
  const hid_t f = file.get();

  EXPECT_EQ(dims_of(f, "/particles/bed/position/value"), (Dims{kFrames, kGrains, 3}));
  EXPECT_EQ(dims_of(f, "/particles/bed/velocity/value"), (Dims{kFrames, kGrains, 3}));
  std::vector<double> expected_position;
  std::vector<double> expected_velocity;
  for (int frame = 0; frame < kFrames; ++frame) {
    for (std::int64_t id : kIds) {
      const Vec3 x = grain_position(frame, id);
      const Vec3 v = grain_velocity(frame, id);
      expected_position.insert(expected_position.end(), {x.x(), x.y(), x.z()});
      expected_velocity.insert(expected_velocity.end(), {v.x(), v.y(), v.z()});
    }
  }
  EXPECT_EQ(read_f64(f, "/particles/bed/position/value"), expected_position);
  EXPECT_EQ(read_f64(f, "/particles/bed/velocity/value"), expected_velocity);
  EXPECT_EQ(read_i64(f, "/particles/bed/position/step"),
            (std::vector<std::int64_t>{0, 1000, 2000}));
  EXPECT_EQ(read_f64(f, "/particles/bed/position/time"), (std::vector<double>{0.0, 0.01, 0.02}));
  EXPECT_EQ(unit_of(f, "/particles/bed/position/value"), "m");
  EXPECT_EQ(unit_of(f, "/particles/bed/position/time"), "s");
  EXPECT_EQ(unit_of(f, "/particles/bed/velocity/value"), "m s-1");
  // Same sampling: velocity's step and time are hard links to position's.
  EXPECT_EQ(object_address(f, "/particles/bed/velocity/step"),
            object_address(f, "/particles/bed/position/step"));
  EXPECT_EQ(object_address(f, "/particles/bed/velocity/time"),
            object_address(f, "/particles/bed/position/time"));

  EXPECT_EQ(read_i64(f, "/particles/bed/id"), kIds);
  std::vector<double> radius;
  for (std::int64_t id : kIds) radius.push_back(grain_radius(id));
  EXPECT_EQ(dims_of(f, "/particles/bed/radius"), (Dims{kGrains}));
  EXPECT_EQ(read_f64(f, "/particles/bed/radius"), radius);
  EXPECT_EQ(unit_of(f, "/particles/bed/radius"), "m");

  EXPECT_EQ(attribute_numbers<int>(f, "/particles/bed/box", "dimension", H5T_NATIVE_INT),
            (std::vector<int>{3}));
  EXPECT_EQ(attribute_strings(f, "/particles/bed/box", "boundary"),
            (std::vector<std::string>{"none", "none", "none"}));
  EXPECT_FALSE(has_attribute(f, "/particles/bed", "warning"));
}

TEST_F(IoTest, ProjectileKinematics) {
  const crater::RunResult result = make_result();
  crater::io::write_result_h5md(dir_ / "result.h5", result);
  Hdf5Handle file = open_file(dir_ / "result.h5");
  const hid_t f = file.get();
  const crater::KinematicsSeries& k = result.kinematics;
  const struct {
    const char* name;
    const std::vector<Vec3>* samples;
    const char* unit;
  } series[] = {{"position", &k.position, "m"},
                {"velocity", &k.velocity, "m s-1"},
                {"acceleration", &k.acceleration, "m s-2"},
                {"angular_velocity", &k.angular_velocity, "rad s-1"},
                {"contact_force", &k.contact_force, "N"}};
  for (const auto& s : series) {
    const std::string element = std::string("/observables/projectile/") + s.name;
    SCOPED_TRACE(element);
    EXPECT_EQ(dims_of(f, element + "/value"), (Dims{kSamples, 3}));
    EXPECT_EQ(read_f64(f, element + "/value"), flat(*s.samples));
    EXPECT_EQ(unit_of(f, element + "/value"), s.unit);
    EXPECT_EQ(read_i64(f, element + "/step"), k.step);
    EXPECT_EQ(read_f64(f, element + "/time"), k.time);
    EXPECT_EQ(unit_of(f, element + "/time"), "s");
  }
}

TEST_F(IoTest, TemperatureSlices) {
  const crater::RunResult result = make_result();
  crater::io::write_result_h5md(dir_ / "result.h5", result);
  Hdf5Handle file = open_file(dir_ / "result.h5");
  const hid_t f = file.get();
  const std::string g = "/observables/granular_temperature_slice";
  const crater::TemperatureSlices& t = result.temperature;
  EXPECT_EQ(dims_of(f, g + "/value"), (Dims{kFrames, 3, 4}));  // [frames][ny][nx]
  std::vector<double> theta;
  std::vector<int> counts;
  for (int frame = 0; frame < kFrames; ++frame) {
    theta.insert(theta.end(), t.theta[frame].begin(), t.theta[frame].end());
    counts.insert(counts.end(), t.grain_count[frame].begin(), t.grain_count[frame].end());
  }
  EXPECT_EQ(read_f64(f, g + "/value"), theta);
  EXPECT_EQ(unit_of(f, g + "/value"), "m+2 s-2");
  EXPECT_EQ(dims_of(f, g + "/grain_count"), (Dims{kFrames, 3, 4}));
  EXPECT_EQ(file_type_class(f, g + "/grain_count"), H5T_INTEGER);
  EXPECT_EQ(read_i32(f, g + "/grain_count"), counts);
  EXPECT_EQ(read_i64(f, g + "/step"), t.step);
  EXPECT_EQ(read_f64(f, g + "/time"), t.time);
  EXPECT_EQ(attribute_numbers<double>(f, g, "origin", H5T_NATIVE_DOUBLE),
            (std::vector<double>{-0.02, -0.015}));
  EXPECT_EQ(attribute_numbers<double>(f, g, "cell_size", H5T_NATIVE_DOUBLE),
            (std::vector<double>{0.01}));
  EXPECT_EQ(attribute_numbers<double>(f, g, "plane_z", H5T_NATIVE_DOUBLE),
            (std::vector<double>{0.0005}));
  EXPECT_EQ(attribute_numbers<int>(f, g, "shape", H5T_NATIVE_INT), (std::vector<int>{3, 4}));
  EXPECT_EQ(attribute_strings(f, g, "axes"), (std::vector<std::string>{"x", "y"}));
  EXPECT_EQ(attribute_string(f, g, "length_unit"), "m");
}

TEST_F(IoTest, HeightMapsAndProfile) {
  const crater::RunResult result = make_result();
  crater::io::write_result_h5md(dir_ / "result.h5", result);
  Hdf5Handle file = open_file(dir_ / "result.h5");
  const hid_t f = file.get();
  const std::string g = "/observables/height_map";
  EXPECT_EQ(dims_of(f, g + "/initial"), (Dims{3, 4}));  // [nz][nx]
  EXPECT_EQ(dims_of(f, g + "/final"), (Dims{3, 4}));
  const std::vector<double> initial = read_f64(f, g + "/initial");
  ASSERT_EQ(initial.size(), 12u);
  for (std::size_t c = 0; c < 12; ++c) {
    EXPECT_EQ(std::bit_cast<std::uint64_t>(initial[c]),
              std::bit_cast<std::uint64_t>(result.height_maps.initial[c]))
        << "cell " << c;  // bitwise: cell 5 is NaN
  }
  EXPECT_EQ(read_f64(f, g + "/final"), result.height_maps.final);
  EXPECT_EQ(unit_of(f, g + "/initial"), "m");
  EXPECT_EQ(unit_of(f, g + "/final"), "m");
  EXPECT_EQ(attribute_numbers<double>(f, g, "origin", H5T_NATIVE_DOUBLE),
            (std::vector<double>{-0.02, -0.02}));
  EXPECT_EQ(attribute_strings(f, g, "axes"), (std::vector<std::string>{"x", "z"}));

  const std::string p = "/observables/crater_profile";
  EXPECT_EQ(read_f64(f, p + "/radius"), result.crater_profile.radius);
  EXPECT_EQ(read_f64(f, p + "/height_change"), result.crater_profile.height_change);
  EXPECT_EQ(unit_of(f, p + "/radius"), "m");
  EXPECT_EQ(unit_of(f, p + "/height_change"), "m");
}

TEST_F(IoTest, SummaryHasEveryField) {
  const crater::RunResult result = make_result();
  crater::io::write_result_h5md(dir_ / "result.h5", result);
  Hdf5Handle file = open_file(dir_ / "result.h5");
  const hid_t f = file.get();
  const crater::ImpactObservables& o = result.observables;
  const crater::RunStatistics& s = result.statistics;
  const struct {
    const char* name;
    double value;
    const char* unit;  // nullptr: dimensionless, no unit attribute
  } numbers[] = {{"impact_speed", o.impact_speed, "m s-1"},
                 {"penetration_depth", o.penetration_depth, "m"},
                 {"max_depth", o.max_depth, "m"},
                 {"crater_diameter", o.crater_diameter, "m"},
                 {"crater_diameter_zero", o.crater_diameter_zero, "m"},
                 {"stopping_time", o.stopping_time, "s"},
                 {"stopping_time_90", o.stopping_time_90, "s"},
                 {"rest_time", o.rest_time, "s"},
                 {"rebound", o.rebound, "m"},
                 {"peak_acceleration_g", o.peak_acceleration_g, nullptr},
                 {"revolution_angle_total", o.revolution_angle_total, "rad"},
                 {"time_step", s.time_step, "s"},
                 {"simulated_time", s.simulated_time, "s"},
                 {"wall_seconds", s.wall_seconds, "s"},
                 {"particle_steps_per_second", s.particle_steps_per_second, "s-1"},
                 {"preparation_wall_seconds", s.preparation_wall_seconds, "s"}};
  const std::string g = "/observables/summary/";
  for (const auto& n : numbers) {
    SCOPED_TRACE(n.name);
    EXPECT_EQ(dims_of(f, g + n.name), Dims{});
    EXPECT_EQ(read_f64(f, g + n.name), std::vector<double>{n.value});
    if (n.unit != nullptr) {
      EXPECT_EQ(unit_of(f, g + n.name), n.unit);
    } else {
      EXPECT_FALSE(has_attribute(f, g + n.name, "unit"));
    }
  }
  EXPECT_EQ(read_f64(f, g + "revolution_angle"), (std::vector<double>{0.0, 0.1, 2.5}));
  EXPECT_EQ(unit_of(f, g + "revolution_angle"), "rad");
  EXPECT_EQ(file_type_class(f, g + "came_to_rest"), H5T_ENUM);
  EXPECT_EQ(read<std::int8_t>(f, g + "came_to_rest", H5T_NATIVE_INT8), std::vector<std::int8_t>{1});
  EXPECT_EQ(read_i64(f, g + "grains"), std::vector<std::int64_t>{s.grains});
  EXPECT_EQ(read_i64(f, g + "steps"), std::vector<std::int64_t>{s.steps});
  EXPECT_EQ(read_i64(f, g + "neighbor_rebuilds"), std::vector<std::int64_t>{s.neighbor_rebuilds});
  EXPECT_EQ(read_strings(f, g + "stop_reason"), std::vector<std::string>{s.stop_reason});
}

TEST_F(IoTest, ParametersHoldSpecVersionAndWarnings) {
  const crater::RunResult result = make_result();
  crater::io::write_result_h5md(dir_ / "result.h5", result);
  Hdf5Handle file = open_file(dir_ / "result.h5");
  const hid_t f = file.get();
  EXPECT_EQ(read_strings(f, "/parameters/spec_json"), std::vector<std::string>{result.spec_json});
  EXPECT_EQ(read_strings(f, "/parameters/engine_version"), std::vector<std::string>{"0.1.0-test"});
  EXPECT_EQ(read_strings(f, "/parameters/warnings"), result.warnings);
  EXPECT_EQ(read_f64(f, "/parameters/packing_fraction"), std::vector<double>{0.61});
  EXPECT_FALSE(has_attribute(f, "/parameters/packing_fraction", "unit"));
  const struct {
    const char* name;
    double value;
    const char* unit;
  } numbers[] = {{"bed_height", 0.05, "m"},
                 {"container_diameter", 0.125, "m"},
                 {"projectile_diameter", 0.015, "m"},
                 {"projectile_mass", 0.0138, "kg"}};
  for (const auto& n : numbers) {
    SCOPED_TRACE(n.name);
    EXPECT_EQ(read_f64(f, std::string("/parameters/") + n.name), std::vector<double>{n.value});
    EXPECT_EQ(unit_of(f, std::string("/parameters/") + n.name), n.unit);
  }
}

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
  EXPECT_EQ(read_f64(file.get(), "/observables/summary/impact_speed"), std::vector<double>{2.5});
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

// ---- prepared bed -----------------------------------------------------------------------

crater::PreparedBed make_bed() {
  crater::PreparedBed bed;
  crater::Particles& g = bed.grains;
  const double tricky[] = {-0.0,      4.9e-324,          1e300, -2.2250738585072014e-308,
                           0.1 + 0.2, 3.141592653589793, -1e-17};
  for (int i = 0; i < 4; ++i) {
    g.add(100 + 7 * i, Vec3(0.001 * i, -0.002 * i, tricky[i]), 0.001 + 1e-5 * i, 2600.0);
    const double a = tricky[i % 7];
    const double b = tricky[(i + 3) % 7];
    g.velocity[i] = Vec3(a, b, 1.0 / 3.0 + i);
    g.angular_velocity[i] = Vec3(b, -a, 7.0 / 9.0);
    g.force[i] = Vec3(1e-3 * i, tricky[(i + 4) % 7], -9.81e-5);
    g.torque[i] = Vec3(tricky[(i + 5) % 7], 0.0, 1e-12 * i);
    g.bottom_history[i] = {Vec3(1e-7 * i, 0.0, tricky[(i + 1) % 7]), Vec3(0.0, 1e-4, -0.0)};
    g.side_history[i] = {Vec3(0.0, 2e-7, 0.0), Vec3(1e-3 * i, 0.0, 0.0)};
    g.projectile_history[i] = {Vec3(tricky[(i + 2) % 7], 0.0, 0.0), Vec3(0.0, 0.0, 1e-5)};
  }
  bed.contacts = {{100, 107, {Vec3(1e-8, 2e-8, -0.0), Vec3(0.1, 0.2, 0.3)}},
                  {100, 114, {Vec3(0.1 + 0.2, 0.0, 4.9e-324), Vec3(0.0, 0.0, 0.0)}},
                  {107, 121, {Vec3(-1e-9, 0.0, 0.0), Vec3(0.0, -1e-6, 0.0)}}};
  bed.container = {0.125, 0.2};
  bed.bottom_height = -0.0512;
  bed.packing_fraction = 0.6123456789;
  bed.settled_time = 0.87;
  bed.inserted_grains = 1234567;
  bed.bed_spec_json = "{\"seed\": 42, \"size_distribution\": [{\"diameter\": 0.002}]}";
  return bed;
}

::testing::AssertionResult same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return ::testing::AssertionFailure() << "sizes differ";
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i])) {
      return ::testing::AssertionFailure() << "index " << i << ": " << a[i] << " vs " << b[i];
    }
  }
  return ::testing::AssertionSuccess();
}

std::vector<double> history_bits(const std::vector<crater::ContactHistory>& h) {
  std::vector<double> out;
  for (const auto& c : h)
    out.insert(out.end(), {c.shear.x(), c.shear.y(), c.shear.z(), c.rolling.x(), c.rolling.y(),
                           c.rolling.z()});
  return out;
}

void expect_same_bed(const crater::PreparedBed& a, const crater::PreparedBed& b) {
  const crater::Particles& x = a.grains;
  const crater::Particles& y = b.grains;
  EXPECT_EQ(x.id, y.id);
  EXPECT_TRUE(same_bits(flat(x.position), flat(y.position)));
  EXPECT_TRUE(same_bits(flat(x.velocity), flat(y.velocity)));
  EXPECT_TRUE(same_bits(flat(x.angular_velocity), flat(y.angular_velocity)));
  EXPECT_TRUE(same_bits(flat(x.force), flat(y.force)));
  EXPECT_TRUE(same_bits(flat(x.torque), flat(y.torque)));
  EXPECT_TRUE(same_bits(x.radius, y.radius));
  EXPECT_TRUE(same_bits(x.mass, y.mass));
  EXPECT_TRUE(same_bits(x.inverse_mass, y.inverse_mass));
  EXPECT_TRUE(same_bits(x.inverse_inertia, y.inverse_inertia));
  EXPECT_TRUE(same_bits(history_bits(x.bottom_history), history_bits(y.bottom_history)));
  EXPECT_TRUE(same_bits(history_bits(x.side_history), history_bits(y.side_history)));
  EXPECT_TRUE(same_bits(history_bits(x.projectile_history), history_bits(y.projectile_history)));
  ASSERT_EQ(a.contacts.size(), b.contacts.size());
  std::vector<crater::ContactHistory> ha;
  std::vector<crater::ContactHistory> hb;
  for (std::size_t i = 0; i < a.contacts.size(); ++i) {
    EXPECT_EQ(a.contacts[i].id_a, b.contacts[i].id_a);
    EXPECT_EQ(a.contacts[i].id_b, b.contacts[i].id_b);
    ha.push_back(a.contacts[i].history);
    hb.push_back(b.contacts[i].history);
  }
  EXPECT_TRUE(same_bits(history_bits(ha), history_bits(hb)));
  EXPECT_TRUE(same_bits({a.container.diameter, a.container.height, a.bottom_height,
                         a.packing_fraction, a.settled_time},
                        {b.container.diameter, b.container.height, b.bottom_height,
                         b.packing_fraction, b.settled_time}));
  EXPECT_EQ(a.inserted_grains, b.inserted_grains);
  EXPECT_EQ(a.bed_spec_json, b.bed_spec_json);
}

TEST_F(IoTest, BedRoundTripIsBitExact) {
  const crater::PreparedBed bed = make_bed();
  crater::io::save_prepared_bed(dir_ / "bed.h5", bed);
  EXPECT_EQ(directory_listing(dir_), std::set<std::string>{"bed.h5"});
  expect_same_bed(bed, crater::io::load_prepared_bed(dir_ / "bed.h5"));
}

TEST_F(IoTest, EmptyBedRoundTrips) {
  crater::PreparedBed bed;  // no grains, no contacts, empty spec string
  crater::io::save_prepared_bed(dir_ / "bed.h5", bed);
  expect_same_bed(bed, crater::io::load_prepared_bed(dir_ / "bed.h5"));
}

TEST_F(IoTest, BedFileCarriesFormatVersion) {
  crater::io::save_prepared_bed(dir_ / "bed.h5", make_bed());
  Hdf5Handle file = open_file(dir_ / "bed.h5");
  EXPECT_EQ(attribute_numbers<int>(file.get(), "/", "format_version", H5T_NATIVE_INT),
            std::vector<int>{crater::io::kPreparedBedFormatVersion});
  EXPECT_EQ(dims_of(file.get(), "/grains/bottom_history/shear"), (Dims{4, 3}));
  EXPECT_EQ(dims_of(file.get(), "/contacts/rolling"), (Dims{3, 3}));
}

// Expects load_prepared_bed to throw a message that names the file and `detail`.
void expect_load_error(const fs::path& path, const std::string& detail) {
  try {
    crater::io::load_prepared_bed(path);
    ADD_FAILURE() << "expected an exception";
  } catch (const std::runtime_error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find(path.string()), std::string::npos) << message;
    EXPECT_NE(message.find(detail), std::string::npos) << message;
  }
}

TEST_F(IoTest, LoadingGarbageOrTruncatedFilesNamesTheFile) {
  const fs::path garbage = dir_ / "garbage.h5";
  std::ofstream(garbage) << "this is not an HDF5 file\n";
  expect_load_error(garbage, "cannot open HDF5 file");
  expect_load_error(dir_ / "missing.h5", "cannot open HDF5 file");

  const fs::path truncated = dir_ / "truncated.h5";
  crater::io::save_prepared_bed(truncated, make_bed());
  fs::resize_file(truncated, fs::file_size(truncated) / 2);
  expect_load_error(truncated, "");
}

// Opens a saved bed for editing with the raw C API.
class EditedBed {
 public:
  explicit EditedBed(const fs::path& path)
      : file_(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose) {}
  hid_t get() const { return file_.get(); }

 private:
  Hdf5Handle file_;
};

TEST_F(IoTest, LoadValidatesVersionLengthsAndValues) {
  const fs::path path = dir_ / "bed.h5";
  {
    crater::io::save_prepared_bed(path, make_bed());
    EditedBed file(path);
    Hdf5Handle attribute(H5Aopen(file.get(), "format_version", H5P_DEFAULT), H5Aclose);
    const int version = 99;
    ASSERT_GE(H5Awrite(attribute.get(), H5T_NATIVE_INT, &version), 0);
  }
  expect_load_error(path, "format_version 99");

  {
    crater::io::save_prepared_bed(path, make_bed());
    EditedBed file(path);
    ASSERT_GE(H5Ldelete(file.get(), "/grains/mass", H5P_DEFAULT), 0);
  }
  expect_load_error(path, "'/grains/mass' is missing");

  crater::PreparedBed short_radius = make_bed();
  {
    crater::io::save_prepared_bed(path, short_radius);
    EditedBed file(path);
    ASSERT_GE(H5Ldelete(file.get(), "/grains/radius", H5P_DEFAULT), 0);
    const double three[] = {0.001, 0.001, 0.001};
    const hsize_t n = 3;
    Hdf5Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
    Hdf5Handle dataset(H5Dcreate2(file.get(), "/grains/radius", H5T_IEEE_F64LE, space.get(),
                                  H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                       H5Dclose);
    ASSERT_GE(H5Dwrite(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, three), 0);
  }
  expect_load_error(path, "'/grains/radius' has shape [3], expected [4]");

  crater::PreparedBed not_finite = make_bed();
  not_finite.grains.velocity[2].y() = std::numeric_limits<double>::quiet_NaN();
  crater::io::save_prepared_bed(path, not_finite);
  expect_load_error(path, "'/grains/velocity' holds a non-finite value at index 7");
}

TEST_F(IoTest, SavingAnInconsistentBedThrowsAndLeavesNothing) {
  crater::PreparedBed bed = make_bed();
  bed.grains.torque.pop_back();
  const fs::path path = dir_ / "bed.h5";
  try {
    crater::io::save_prepared_bed(path, bed);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find(path.string()), std::string::npos) << message;
    EXPECT_NE(message.find("torque has 3 entries, expected 4"), std::string::npos) << message;
  }
  EXPECT_TRUE(directory_listing(dir_).empty());
}

}  // namespace
