// Small readers for HDF5 datasets and attributes on the C API. Each throws std::runtime_error
// naming the dataset or attribute ("dataset '/grains/mass': ...") when it is missing or has
// the wrong type or shape; callers prefix the file name.
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

#include "crater/io/hdf5_write.hpp"

namespace crater::io {

template <class T>
struct Hdf5Array {
  Dims dims;  // empty for a scalar dataset
  std::vector<T> values;
};

// True when every link along the absolute path exists ("/grains/position").
bool path_exists(hid_t file, const std::string& path);

// A whole dataset of floating-point (double) or integer (int64_t, int) class.
template <class T>
Hdf5Array<T> read_array(hid_t file, const std::string& path);

// A dataset holding exactly one value (scalar dataspace or one element).
template <class T>
T read_scalar(hid_t file, const std::string& path);

// A scalar string dataset, variable- or fixed-length.
std::string read_string(hid_t file, const std::string& path);

template <class T>
T read_scalar_attribute(hid_t object, const std::string& name);

std::string read_string_attribute(hid_t object, const std::string& name);

}  // namespace crater::io
