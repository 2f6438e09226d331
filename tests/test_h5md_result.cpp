// The H5MD result file, read back with the plain HDF5 C API: its metadata, the particle
// series in the first frame's order, the projectile, θ slices, height maps, summary, parameters.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "crater/io/h5md_writer.hpp"
#include "crater/io/xdmf_writer.hpp"
#include "h5md_test_support.hpp"

namespace {

using namespace crater::io_testing;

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
  } numbers[] = {{"impact_speed_m_s", o.impact_speed, "m s-1"},
                 {"penetration_depth_m", o.penetration_depth, "m"},
                 {"max_depth_m", o.max_depth, "m"},
                 {"crater_diameter_m", o.crater_diameter, "m"},
                 {"crater_diameter_zero_m", o.crater_diameter_zero, "m"},
                 {"stopping_time_s", o.stopping_time, "s"},
                 {"stopping_time_90_s", o.stopping_time_90, "s"},
                 {"rest_time_s", o.rest_time, "s"},
                 {"rebound_m", o.rebound, "m"},
                 {"peak_acceleration_g", o.peak_acceleration_g, nullptr},
                 {"crater_diameter_bounded_m", o.crater_diameter_bounded, "m"},
                 {"surface_settlement_m", o.surface_settlement, "m"},
                 {"crater_diameter_zero_far_field_m", o.crater_diameter_zero_far_field, "m"},
                 {"crater_diameter_far_field_m", o.crater_diameter_far_field, "m"},
                 {"peak_acceleration_50us_g", o.peak_acceleration_50us_g, nullptr},
                 {"peak_acceleration_100us_g", o.peak_acceleration_100us_g, nullptr},
                 {"peak_acceleration_200us_g", o.peak_acceleration_200us_g, nullptr},
                 {"packing_fraction_surface", result.packing_fraction_surface, nullptr},
                 {"revolution_angle_total_rad", o.revolution_angle_total, "rad"},
                 {"time_step_s", s.time_step, "s"},
                 {"simulated_time_s", s.simulated_time, "s"},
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
  EXPECT_EQ(read_f64(f, g + "revolution_angle_rad"), (std::vector<double>{0.0, 0.1, 2.5}));
  EXPECT_EQ(unit_of(f, g + "revolution_angle_rad"), "rad");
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

}  // namespace
