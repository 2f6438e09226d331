#include "crater/io/bed_file.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "crater/files/atomic_output.hpp"
#include "crater/io/hdf5_error.hpp"
#include "crater/io/hdf5_file.hpp"
#include "crater/io/hdf5_read.hpp"
#include "crater/io/hdf5_write.hpp"

namespace crater::io {
namespace {

constexpr const char* kFormatName = "crater prepared bed";

// The grain fields a bed stores are those of particle_fields() marked kSaved, by their names
// there (position, velocity, ..., bottom_history/{shear,rolling}, ...); the quiescence state is
// not stored: a loaded bed starts awake.
template <class Visit>
void for_each_saved_field(Visit&& visit) {
  for_each_particle_field([&](const auto& f) {
    if constexpr (std::decay_t<decltype(f)>::life == FieldLife::kSaved) visit(f);
  });
}

// ---- saving -------------------------------------------------------------------------------

void require_length(std::size_t actual, std::size_t expected, const std::string& what) {
  if (actual != expected) {
    throw std::runtime_error(what + " has " + std::to_string(actual) + " entries, expected " +
                             std::to_string(expected) + " (one per grain)");
  }
}

void check_lengths(const Particles& g) {
  const std::size_t n = g.id.size();
  for_each_saved_field([&](const auto& f) { require_length((g.*f.member).size(), n, f.name); });
}

void write_vectors(hid_t group, const char* name, const std::vector<Vec3>& vectors,
                   const char* unit) {
  set_unit(write_vec3_array(group, name, vectors).get(), unit);
}

template <class Record>
void write_histories(hid_t group, const std::vector<Record>& records, auto history_of) {
  std::vector<Vec3> shear;
  std::vector<Vec3> rolling;
  shear.reserve(records.size());
  rolling.reserve(records.size());
  for (const Record& record : records) {
    shear.push_back(history_of(record).shear);
    rolling.push_back(history_of(record).rolling);
  }
  write_vectors(group, "shear", shear, "m");
  write_vectors(group, "rolling", rolling, "rad");
}

// One field's dataset(s): ids bare, numbers and vectors with their unit, a history as a group of
// two vector datasets.
template <class T, FieldLife Life>
void write_field(hid_t grains, const ParticleField<T, Life>& f, const std::vector<T>& values) {
  if constexpr (std::is_same_v<T, ContactHistory>) {
    Hdf5Handle group = create_group(grains, f.name);
    write_histories(group.get(), values, [](const ContactHistory& c) { return c; });
  } else if constexpr (std::is_same_v<T, Vec3>) {
    write_vectors(grains, f.name, values, f.unit);
  } else {
    Hdf5Handle data = write_vector(grains, f.name, values);
    if (*f.unit != '\0') set_unit(data.get(), f.unit);
  }
}

}  // namespace

void write_grains_group(hid_t file, const Particles& g, bool run_state) {
  Hdf5Handle grains = create_group(file, "grains");
  for_each_particle_field([&](const auto& f) {
    if (run_state || std::decay_t<decltype(f)>::life == FieldLife::kSaved)
      write_field(grains.get(), f, g.*f.member);
  });
}

void write_contacts_group(hid_t file, const std::vector<PairContactRecord>& contacts) {
  Hdf5Handle group = create_group(file, "contacts");
  std::vector<std::int64_t> id_a;
  std::vector<std::int64_t> id_b;
  for (const PairContactRecord& c : contacts) {
    id_a.push_back(c.id_a);
    id_b.push_back(c.id_b);
  }
  write_vector(group.get(), "id_a", id_a);
  write_vector(group.get(), "id_b", id_b);
  write_histories(group.get(), contacts,
                  [](const PairContactRecord& c) -> const ContactHistory& { return c.history; });
}

namespace {

void write_bed_file(const std::filesystem::path& path, const PreparedBed& bed) {
  Hdf5Handle file = create_file(path);
  const hid_t f = file.get();
  write_fixed_string_attribute(f, "format", kFormatName);
  write_attribute(f, "format_version", kPreparedBedFormatVersion);
  write_grains_group(f, bed.grains, false);
  write_contacts_group(f, bed.contacts);
  Hdf5Handle container = create_group(f, "container");
  set_unit(write_scalar(container.get(), "diameter", bed.container.diameter).get(), "m");
  set_unit(write_scalar(container.get(), "height", bed.container.height).get(), "m");
  set_unit(write_scalar(f, "bottom_height", bed.bottom_height).get(), "m");
  write_scalar(f, "packing_fraction", bed.packing_fraction);
  set_unit(write_scalar(f, "settled_time", bed.settled_time).get(), "s");
  write_scalar(f, "inserted_grains", bed.inserted_grains);
  write_string(f, "bed_spec_json", bed.bed_spec_json);
  check_status(file.close(), "cannot close (flush) '" + path.string() + "'");
}

// ---- loading ------------------------------------------------------------------------------

void require_finite(const std::vector<double>& values, const std::string& path) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      throw std::runtime_error("dataset '" + path + "' holds a non-finite value at index " +
                               std::to_string(i));
    }
  }
}

void require_dims(const Dims& actual, const Dims& expected, const std::string& path) {
  if (actual == expected) return;
  auto text = [](const Dims& dims) {
    std::string s;
    for (hsize_t d : dims) s += "[" + std::to_string(d) + "]";
    return s.empty() ? std::string("[] (scalar)") : s;
  };
  throw std::runtime_error("dataset '" + path + "' has shape " + text(actual) + ", expected " +
                           text(expected));
}

std::vector<double> read_doubles(hid_t file, const std::string& path, const Dims& dims) {
  Hdf5Array<double> array = read_array<double>(file, path);
  require_dims(array.dims, dims, path);
  require_finite(array.values, path);
  return std::move(array.values);
}

std::vector<Vec3> read_vectors(hid_t file, const std::string& path, std::size_t n) {
  const std::vector<double> flat = read_doubles(file, path, {n, 3});
  std::vector<Vec3> vectors(n);
  for (std::size_t i = 0; i < n; ++i)
    vectors[i] = Vec3(flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]);
  return vectors;
}

std::vector<ContactHistory> read_histories(hid_t file, const std::string& group, std::size_t n) {
  const std::vector<Vec3> shear = read_vectors(file, group + "/shear", n);
  const std::vector<Vec3> rolling = read_vectors(file, group + "/rolling", n);
  std::vector<ContactHistory> histories(n);
  for (std::size_t i = 0; i < n; ++i) histories[i] = ContactHistory{shear[i], rolling[i]};
  return histories;
}

std::vector<std::int64_t> read_ids(hid_t file, const std::string& path) {
  Hdf5Array<std::int64_t> ids = read_array<std::int64_t>(file, path);
  if (ids.dims.size() != 1) require_dims(ids.dims, {ids.values.size()}, path);
  return std::move(ids.values);
}

void require_positive(const std::vector<double>& values, const std::string& path) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!(values[i] > 0.0)) {
      throw std::runtime_error("dataset '" + path + "' holds a non-positive value at index " +
                               std::to_string(i));
    }
  }
}

void check_format(hid_t file) {
  if (H5Aexists(file, "format") <= 0) {
    throw std::runtime_error("no 'format' attribute on '/': not a prepared-bed file");
  }
  const std::string format = read_string_attribute(file, "format");
  if (format != kFormatName) {
    throw std::runtime_error("attribute 'format' is '" + format + "', expected '" + kFormatName +
                             "': not a prepared-bed file");
  }
  const int version = read_scalar_attribute<int>(file, "format_version");
  if (version != kPreparedBedFormatVersion) {
    throw std::runtime_error("format_version " + std::to_string(version) +
                             " is not supported (this build reads version " +
                             std::to_string(kPreparedBedFormatVersion) + ")");
  }
}

template <class T>
std::vector<T> read_integers(hid_t file, const std::string& path, std::size_t n) {
  Hdf5Array<T> array = read_array<T>(file, path);
  require_dims(array.dims, {n}, path);
  return std::move(array.values);
}

template <class T, FieldLife Life>
std::vector<T> read_field(hid_t file, const ParticleField<T, Life>& f, std::size_t n) {
  const std::string path = std::string("/grains/") + f.name;
  if constexpr (std::is_same_v<T, ContactHistory>) {
    return read_histories(file, path, n);
  } else if constexpr (std::is_same_v<T, Vec3>) {
    return read_vectors(file, path, n);
  } else if constexpr (std::is_same_v<T, double>) {
    return read_doubles(file, path, {n});
  } else if constexpr (std::is_same_v<T, std::int64_t>) {
    return read_ids(file, path);
  } else {
    static_assert(std::is_same_v<T, std::uint8_t> || std::is_same_v<T, std::int32_t>,
                  "a grain field of a type the bed cannot read");
    return read_integers<T>(file, path, n);
  }
}

}  // namespace

// The ids come first in the list and fix the grain count for the other fields.
Particles read_grains_group(hid_t file, bool run_state) {
  Particles g;
  for_each_saved_field([&](const auto& f) { g.*f.member = read_field(file, f, g.id.size()); });
  require_positive(g.radius, "/grains/radius");
  require_positive(g.mass, "/grains/mass");
  g.wake_all();  // the run-state fields, one blank entry per grain
  if (!run_state) return g;
  for_each_particle_field([&](const auto& f) {
    if constexpr (std::decay_t<decltype(f)>::life == FieldLife::kRunState)
      g.*f.member = read_field(file, f, g.id.size());
  });
  return g;
}

std::vector<PairContactRecord> read_contacts_group(hid_t file) {
  const std::vector<std::int64_t> id_a = read_ids(file, "/contacts/id_a");
  const std::size_t m = id_a.size();
  const std::vector<std::int64_t> id_b = read_ids(file, "/contacts/id_b");
  if (id_b.size() != m) require_dims({id_b.size()}, {m}, "/contacts/id_b");
  const std::vector<ContactHistory> histories = read_histories(file, "/contacts", m);
  std::vector<PairContactRecord> contacts(m);
  for (std::size_t i = 0; i < m; ++i)
    contacts[i] = PairContactRecord{id_a[i], id_b[i], histories[i]};
  return contacts;
}

namespace {

double read_finite(hid_t file, const std::string& path) {
  const double value = read_scalar<double>(file, path);
  require_finite({value}, path);
  return value;
}

PreparedBed read_bed_file(const std::filesystem::path& path) {
  Hdf5Handle file = open_file_read_only(path);
  const hid_t f = file.get();
  check_format(f);
  PreparedBed bed;
  bed.grains = read_grains_group(f, false);
  bed.contacts = read_contacts_group(f);
  bed.container.diameter = read_finite(f, "/container/diameter");
  bed.container.height = read_finite(f, "/container/height");
  bed.bottom_height = read_finite(f, "/bottom_height");
  bed.packing_fraction = read_finite(f, "/packing_fraction");
  bed.settled_time = read_finite(f, "/settled_time");
  bed.inserted_grains = read_scalar<std::int64_t>(f, "/inserted_grains");
  bed.bed_spec_json = read_string(f, "/bed_spec_json");
  return bed;
}

}  // namespace

void save_prepared_bed(const std::filesystem::path& path, const crater::PreparedBed& bed) {
  try {
    check_lengths(bed.grains);
    AtomicOutput output(path);
    Hdf5ErrorSilencer silence;
    write_bed_file(output.temporary_path(), bed);
    output.commit();
  } catch (const std::exception& error) {
    throw std::runtime_error("cannot save prepared bed '" + path.string() + "': " + error.what());
  }
}

crater::PreparedBed load_prepared_bed(const std::filesystem::path& path) {
  try {
    Hdf5ErrorSilencer silence;
    return read_bed_file(path);
  } catch (const std::exception& error) {
    throw std::runtime_error("cannot load prepared bed '" + path.string() + "': " + error.what());
  }
}

}  // namespace crater::io
