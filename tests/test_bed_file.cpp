// Prepared-bed files: a bit-exact round trip, the format version, and loading that names the
// file and what is wrong with it.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <bit>
#include <cstdint>
#include <fstream>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "crater/io/bed_file.hpp"
#include "crater/state/prepared_bed.hpp"
#include "h5md_test_support.hpp"

namespace {

using namespace crater::io_testing;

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
