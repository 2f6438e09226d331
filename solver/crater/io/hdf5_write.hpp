// Small writers for HDF5 groups, datasets and attributes on the C API.
// Numbers are stored little-endian IEEE / two's complement whatever the host, and doubles are
// written without conversion, so a value read back is bit-for-bit the value written.
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

#include "crater/core/vec3.hpp"
#include "crater/io/hdf5_handle.hpp"

namespace crater::io {

using Dims = std::vector<hsize_t>;

// Memory and file types of the element types crater stores (double, int64_t, int, uint8_t).
template <class T>
struct Hdf5Type;
template <>
struct Hdf5Type<double> {
  static hid_t memory() { return H5T_NATIVE_DOUBLE; }
  static hid_t file() { return H5T_IEEE_F64LE; }
};
template <>
struct Hdf5Type<std::int64_t> {
  static hid_t memory() { return H5T_NATIVE_INT64; }
  static hid_t file() { return H5T_STD_I64LE; }
};
template <>
struct Hdf5Type<std::uint8_t> {
  static hid_t memory() { return H5T_NATIVE_UINT8; }
  static hid_t file() { return H5T_STD_U8LE; }
};
template <>
struct Hdf5Type<int> {
  static hid_t memory() { return H5T_NATIVE_INT; }
  static hid_t file() { return H5T_STD_I32LE; }
};

// Number of elements of an array with these dimensions (1 for a scalar: empty dims).
hsize_t element_count(const Dims& dims);

// A dataspace: scalar for empty dims, else simple with these (fixed) dimensions.
Hdf5Handle create_dataspace(const Dims& dims);

Hdf5Handle create_group(hid_t parent, const std::string& name);

// A contiguous dataset of fixed dimensions filled from `data` (element_count(dims) values,
// row-major). Returns the open dataset so the caller can attach attributes such as a unit.
template <class T>
Hdf5Handle write_dataset(hid_t parent, const std::string& name, const Dims& dims, const T* data);

template <class T>
Hdf5Handle write_vector(hid_t parent, const std::string& name, const std::vector<T>& values) {
  return write_dataset(parent, name, Dims{values.size()}, values.data());
}

template <class T>
Hdf5Handle write_scalar(hid_t parent, const std::string& name, T value) {
  return write_dataset(parent, name, Dims{}, &value);
}

// The vectors as one row-major [n][3] buffer.
std::vector<double> flatten(const std::vector<Vec3>& vectors);

// A [n][3] float64 dataset of the vectors.
Hdf5Handle write_vec3_array(hid_t parent, const std::string& name,
                            const std::vector<Vec3>& vectors);

// A scalar of h5py's boolean type (an int8 enum FALSE = 0, TRUE = 1), read back as numpy bool.
Hdf5Handle write_bool(hid_t parent, const std::string& name, bool value);

// Variable-length UTF-8 strings: a scalar dataset, or a [n] dataset.
Hdf5Handle write_string(hid_t parent, const std::string& name, const std::string& value);
Hdf5Handle write_strings(hid_t parent, const std::string& name,
                         const std::vector<std::string>& values);

template <class T>
void write_attribute(hid_t object, const std::string& name, T value);
template <class T>
void write_attribute(hid_t object, const std::string& name, const std::vector<T>& values);

// Variable-length string attribute (what H5MD's units module prescribes for `unit`).
void write_string_attribute(hid_t object, const std::string& name, const std::string& value);

// Fixed-length, null-terminated string attributes (what H5MD prescribes for its metadata,
// e.g. creator/name, and for box/boundary).
void write_fixed_string_attribute(hid_t object, const std::string& name, const std::string& value);
void write_fixed_string_attribute(hid_t object, const std::string& name,
                                  const std::vector<std::string>& values);

// The H5MD `unit` attribute ("m", "m s-1", "m+2 s-2", ...).
inline void set_unit(hid_t object, const std::string& unit) {
  write_string_attribute(object, "unit", unit);
}

}  // namespace crater::io
