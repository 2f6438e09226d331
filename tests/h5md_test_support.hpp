// Shared by the result-file and bed-file tests: HDF5 read-back helpers written against the
// plain HDF5 C API (independent of the code under test), a synthetic RunResult, and a fixture
// giving each test a fresh directory. These binaries never call MPI_Init: they also check that
// the parallel HDF5 build works with the default serial file access on its own.
#pragma once

#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "crater/io/hdf5_handle.hpp"
#include "crater/state/run_result.hpp"

namespace crater::io_testing {

namespace fs = std::filesystem;
using crater::Vec3;
using crater::io::Hdf5Handle;
using Dims = std::vector<hsize_t>;

// ---- HDF5 read-back helpers (independent of the code under test) ------------------------

inline Hdf5Handle open_file(const fs::path& path) {
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) throw std::runtime_error("cannot open " + path.string());
  return Hdf5Handle(id, H5Fclose);
}

inline bool exists(hid_t file, const std::string& path) {
  for (std::size_t end = path.find('/', 1);; end = path.find('/', end + 1)) {
    if (H5Lexists(file, path.substr(0, end).c_str(), H5P_DEFAULT) <= 0) return false;
    if (end == std::string::npos) return true;
  }
}

inline Hdf5Handle open_dataset(hid_t file, const std::string& path) {
  const hid_t id = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  if (id < 0) throw std::runtime_error("no dataset " + path);
  return Hdf5Handle(id, H5Dclose);
}

inline Dims dims_of(hid_t file, const std::string& path) {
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

inline std::vector<double> read_f64(hid_t file, const std::string& path) {
  return read<double>(file, path, H5T_NATIVE_DOUBLE);
}
inline std::vector<std::int64_t> read_i64(hid_t file, const std::string& path) {
  return read<std::int64_t>(file, path, H5T_NATIVE_INT64);
}
inline std::vector<int> read_i32(hid_t file, const std::string& path) {
  return read<int>(file, path, H5T_NATIVE_INT);
}

inline H5T_class_t file_type_class(hid_t file, const std::string& path) {
  Hdf5Handle dataset = open_dataset(file, path);
  Hdf5Handle type(H5Dget_type(dataset.get()), H5Tclose);
  return H5Tget_class(type.get());
}

inline Hdf5Handle open_attribute(hid_t file, const std::string& object, const std::string& name) {
  const hid_t id = H5Aopen_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
  if (id < 0) throw std::runtime_error("no attribute " + name + " on " + object);
  return Hdf5Handle(id, H5Aclose);
}

// String attribute(s), fixed or variable length; `variable` reports which it was.
inline std::vector<std::string> attribute_strings(hid_t file, const std::string& object,
                                                  const std::string& name,
                                                  bool* variable = nullptr) {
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

inline std::string attribute_string(hid_t file, const std::string& object, const std::string& name,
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

inline std::vector<std::string> read_strings(hid_t file, const std::string& path) {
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

inline std::string unit_of(hid_t file, const std::string& path) {
  bool variable = false;
  const std::string unit = attribute_string(file, path, "unit", &variable);
  EXPECT_TRUE(variable) << "H5MD units are variable-length strings: " << path;
  return unit;
}

inline bool has_attribute(hid_t file, const std::string& object, const std::string& name) {
  return H5Aexists_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT) > 0;
}

inline haddr_t object_address(hid_t file, const std::string& path) {
  H5O_info_t info;
  H5Oget_info_by_name2(file, path.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT);
  return info.addr;
}

inline std::vector<double> flat(const std::vector<Vec3>& vectors) {
  std::vector<double> out;
  for (const Vec3& v : vectors) out.insert(out.end(), {v.x(), v.y(), v.z()});
  return out;
}

inline std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

inline std::size_t count_of(const std::string& text, const std::string& needle) {
  std::size_t count = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos;
       at = text.find(needle, at + needle.size())) {
    ++count;
  }
  return count;
}

inline std::set<std::string> directory_listing(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.insert(entry.path().filename());
  return names;
}

// ---- synthetic data ---------------------------------------------------------------------

constexpr int kGrains = 5;
constexpr int kFrames = 3;
constexpr int kSamples = 10;

inline Vec3 grain_position(int frame, std::int64_t id) {
  return Vec3(0.001 * static_cast<double>(id) + frame, 0.002 * static_cast<double>(id),
              -0.003 * static_cast<double>(id) + 0.1 * frame);
}
inline Vec3 grain_velocity(int frame, std::int64_t id) {
  return Vec3(-0.5 * static_cast<double>(id), 0.25 * frame, 1.0 / (1.0 + static_cast<double>(id)));
}
inline double grain_radius(std::int64_t id) { return 0.001 + 0.0001 * static_cast<double>(id); }

inline crater::ParticleSnapshot make_snapshot(int frame, const std::vector<std::int64_t>& ids) {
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

inline const std::vector<std::int64_t> kIds{10, 11, 12, 13, 14};

inline crater::RunResult make_result() {
  crater::RunResult r;
  r.engine_version = "0.1.0-test";
  r.spec_json = "{\"name\": \"unit \\u00e9\", \"bed\": {\"grains\": 5}}";
  r.packing_fraction = 0.61;
  r.packing_fraction_surface = 0.585;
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
  o.crater_diameter_bounded = 0.058;
  o.surface_settlement = -0.0007;
  o.crater_diameter_zero_far_field = 0.055;
  o.crater_diameter_far_field = 0.063;
  o.stopping_time_censored = true;
  o.peak_acceleration_50us_g = 33.5;
  o.peak_acceleration_100us_g = 31.5;
  o.peak_acceleration_200us_g = 28.25;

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

}  // namespace crater::io_testing
