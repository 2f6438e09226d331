#include "crater/io/hdf5_read.hpp"

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "crater/io/hdf5_error.hpp"

namespace crater::io {
namespace {

template <class T>
constexpr H5T_class_t expected_class() {
  if constexpr (std::is_floating_point_v<T>) {
    return H5T_FLOAT;
  } else {
    return H5T_INTEGER;
  }
}

const char* class_name(H5T_class_t type_class) {
  switch (type_class) {
    case H5T_INTEGER:
      return "integer";
    case H5T_FLOAT:
      return "floating-point";
    case H5T_STRING:
      return "string";
    case H5T_ENUM:
      return "enum";
    case H5T_COMPOUND:
      return "compound";
    default:
      return "other";
  }
}

Hdf5Handle open_dataset(hid_t file, const std::string& path) {
  if (!path_exists(file, path)) throw std::runtime_error("dataset '" + path + "' is missing");
  return checked_handle(H5Dopen2(file, path.c_str(), H5P_DEFAULT), H5Dclose,
                        "dataset '" + path + "' cannot be opened");
}

Dims dataset_dims(hid_t dataset, const std::string& what) {
  Hdf5Handle space = checked_handle(H5Dget_space(dataset), H5Sclose, what + ": no dataspace");
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) throw_hdf5_error(what + ": unreadable dataspace");
  Dims dims(static_cast<std::size_t>(rank));
  if (rank > 0) {
    check_status(H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr),
                 what + ": unreadable dimensions");
  }
  return dims;
}

H5T_class_t type_class_of(hid_t type_owner, bool is_attribute, const std::string& what) {
  Hdf5Handle type = checked_handle(is_attribute ? H5Aget_type(type_owner) : H5Dget_type(type_owner),
                                   H5Tclose, what + ": unreadable type");
  return H5Tget_class(type.get());
}

void expect_class(H5T_class_t actual, H5T_class_t expected, const std::string& what) {
  if (actual != expected) {
    throw std::runtime_error(what + " has " + class_name(actual) + " type, expected " +
                             class_name(expected));
  }
}

// Reads one string from a dataset or attribute whose type is `file_type`.
template <class ReadFn>
std::string read_one_string(hid_t file_type, const std::string& what, ReadFn read) {
  if (H5Tget_class(file_type) != H5T_STRING) {
    throw std::runtime_error(what + " has " + class_name(H5Tget_class(file_type)) +
                             " type, expected string");
  }
  Hdf5Handle memory_type = checked_handle(H5Tcopy(H5T_C_S1), H5Tclose, what);
  // HDF5 has no conversion between character sets: read UTF-8 text as UTF-8.
  check_status(H5Tset_cset(memory_type.get(), H5Tget_cset(file_type)), what);
  if (H5Tis_variable_str(file_type) > 0) {
    check_status(H5Tset_size(memory_type.get(), H5T_VARIABLE), what);
    char* pointer = nullptr;
    check_status(read(memory_type.get(), &pointer), what + " cannot be read");
    std::string value = pointer != nullptr ? pointer : "";
    H5free_memory(pointer);
    return value;
  }
  const std::size_t size = H5Tget_size(file_type);
  check_status(H5Tset_size(memory_type.get(), size + 1), what);  // room for a terminator
  check_status(H5Tset_strpad(memory_type.get(), H5T_STR_NULLTERM), what);
  std::vector<char> buffer(size + 1, '\0');
  check_status(read(memory_type.get(), buffer.data()), what + " cannot be read");
  return std::string(buffer.data());
}

}  // namespace

bool path_exists(hid_t file, const std::string& path) {
  // H5Lexists fails (rather than returning false) when an intermediate group is missing, so
  // check each prefix in turn.
  for (std::size_t end = path.find('/', 1);; end = path.find('/', end + 1)) {
    const std::string prefix = path.substr(0, end);
    if (H5Lexists(file, prefix.c_str(), H5P_DEFAULT) <= 0) {
      (void)take_hdf5_error();
      return false;
    }
    if (end == std::string::npos) return true;
  }
}

template <class T>
Hdf5Array<T> read_array(hid_t file, const std::string& path) {
  const std::string what = "dataset '" + path + "'";
  Hdf5Handle dataset = open_dataset(file, path);
  expect_class(type_class_of(dataset.get(), false, what), expected_class<T>(), what);
  Hdf5Array<T> array;
  array.dims = dataset_dims(dataset.get(), what);
  array.values.resize(element_count(array.dims));
  if (!array.values.empty()) {
    check_status(H5Dread(dataset.get(), Hdf5Type<T>::memory(), H5S_ALL, H5S_ALL, H5P_DEFAULT,
                         array.values.data()),
                 what + " cannot be read");
  }
  return array;
}

template Hdf5Array<double> read_array<double>(hid_t, const std::string&);
template Hdf5Array<std::int64_t> read_array<std::int64_t>(hid_t, const std::string&);
template Hdf5Array<int> read_array<int>(hid_t, const std::string&);
template Hdf5Array<std::uint8_t> read_array<std::uint8_t>(hid_t, const std::string&);

template <class T>
T read_scalar(hid_t file, const std::string& path) {
  Hdf5Array<T> array = read_array<T>(file, path);
  if (array.values.size() != 1) {
    throw std::runtime_error("dataset '" + path + "' holds " + std::to_string(array.values.size()) +
                             " values, expected one");
  }
  return array.values.front();
}

template double read_scalar<double>(hid_t, const std::string&);
template std::int64_t read_scalar<std::int64_t>(hid_t, const std::string&);
template int read_scalar<int>(hid_t, const std::string&);

std::string read_string(hid_t file, const std::string& path) {
  const std::string what = "dataset '" + path + "'";
  Hdf5Handle dataset = open_dataset(file, path);
  if (element_count(dataset_dims(dataset.get(), what)) != 1) {
    throw std::runtime_error(what + " is not a single string");
  }
  Hdf5Handle type = checked_handle(H5Dget_type(dataset.get()), H5Tclose, what);
  return read_one_string(type.get(), what, [&](hid_t memory_type, void* buffer) {
    return H5Dread(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer);
  });
}

namespace {

Hdf5Handle open_attribute(hid_t object, const std::string& name, const std::string& what) {
  if (H5Aexists(object, name.c_str()) <= 0) {
    (void)take_hdf5_error();
    throw std::runtime_error(what + " is missing");
  }
  return checked_handle(H5Aopen(object, name.c_str(), H5P_DEFAULT), H5Aclose,
                        what + " cannot be opened");
}

std::string attribute_what(hid_t object, const std::string& name) {
  return "attribute '" + name + "' of '" + object_path(object) + "'";
}

}  // namespace

template <class T>
T read_scalar_attribute(hid_t object, const std::string& name) {
  const std::string what = attribute_what(object, name);
  Hdf5Handle attribute = open_attribute(object, name, what);
  expect_class(type_class_of(attribute.get(), true, what), expected_class<T>(), what);
  Hdf5Handle space = checked_handle(H5Aget_space(attribute.get()), H5Sclose, what);
  if (H5Sget_simple_extent_npoints(space.get()) != 1) {
    throw std::runtime_error(what + " is not a single value");
  }
  T value{};
  check_status(H5Aread(attribute.get(), Hdf5Type<T>::memory(), &value), what + " cannot be read");
  return value;
}

template double read_scalar_attribute<double>(hid_t, const std::string&);
template std::int64_t read_scalar_attribute<std::int64_t>(hid_t, const std::string&);
template int read_scalar_attribute<int>(hid_t, const std::string&);

std::string read_string_attribute(hid_t object, const std::string& name) {
  const std::string what = attribute_what(object, name);
  Hdf5Handle attribute = open_attribute(object, name, what);
  Hdf5Handle space = checked_handle(H5Aget_space(attribute.get()), H5Sclose, what);
  if (H5Sget_simple_extent_npoints(space.get()) != 1) {
    throw std::runtime_error(what + " is not a single string");
  }
  Hdf5Handle type = checked_handle(H5Aget_type(attribute.get()), H5Tclose, what);
  return read_one_string(type.get(), what, [&](hid_t memory_type, void* buffer) {
    return H5Aread(attribute.get(), memory_type, buffer);
  });
}

}  // namespace crater::io
