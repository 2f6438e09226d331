#include "crater/io/hdf5_write.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "crater/io/hdf5_error.hpp"

namespace crater::io {
namespace {

std::string where(hid_t parent, const std::string& name) {
  std::string path = object_path(parent);
  if (path.empty() || path.back() != '/') path += '/';
  return "'" + path + name + "'";
}

// A variable-length string type; UTF-8 for free text (specs, warnings), ASCII for units.
Hdf5Handle variable_string_type(H5T_cset_t charset) {
  Hdf5Handle type = checked_handle(H5Tcopy(H5T_C_S1), H5Tclose, "copying the string type");
  check_status(H5Tset_size(type.get(), H5T_VARIABLE), "making a variable-length string type");
  check_status(H5Tset_cset(type.get(), charset), "setting a string character set");
  return type;
}

Hdf5Handle fixed_string_type(std::size_t size) {
  Hdf5Handle type = checked_handle(H5Tcopy(H5T_C_S1), H5Tclose, "copying the string type");
  check_status(H5Tset_size(type.get(), size), "sizing a fixed-length string type");
  check_status(H5Tset_strpad(type.get(), H5T_STR_NULLTERM), "setting string padding");
  return type;
}

Hdf5Handle create_dataset(hid_t parent, const std::string& name, hid_t file_type, hid_t space) {
  return checked_handle(
      H5Dcreate2(parent, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      H5Dclose, "cannot create dataset " + where(parent, name));
}

void write_attribute_raw(hid_t object, const std::string& name, hid_t file_type, hid_t memory_type,
                         const Dims& dims, const void* data) {
  const std::string context = "cannot write attribute '" + name + "' of " + where(object, "");
  Hdf5Handle space = create_dataspace(dims);
  Hdf5Handle attribute = checked_handle(
      H5Acreate2(object, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
      context);
  if (element_count(dims) > 0) check_status(H5Awrite(attribute.get(), memory_type, data), context);
}

std::vector<const char*> c_strings(const std::vector<std::string>& values) {
  std::vector<const char*> pointers;
  pointers.reserve(values.size());
  for (const std::string& value : values) pointers.push_back(value.c_str());
  return pointers;
}

}  // namespace

hsize_t element_count(const Dims& dims) {
  hsize_t count = 1;
  for (hsize_t d : dims) count *= d;
  return count;
}

Hdf5Handle create_dataspace(const Dims& dims) {
  if (dims.empty()) {
    return checked_handle(H5Screate(H5S_SCALAR), H5Sclose, "cannot create a scalar dataspace");
  }
  return checked_handle(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                        H5Sclose, "cannot create a dataspace");
}

Hdf5Handle create_group(hid_t parent, const std::string& name) {
  return checked_handle(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                        H5Gclose, "cannot create group " + where(parent, name));
}

template <class T>
Hdf5Handle write_dataset(hid_t parent, const std::string& name, const Dims& dims, const T* data) {
  Hdf5Handle space = create_dataspace(dims);
  Hdf5Handle dataset = create_dataset(parent, name, Hdf5Type<T>::file(), space.get());
  // A zero-sized dataset has nothing to write, and its data pointer may be null.
  if (element_count(dims) > 0) {
    check_status(
        H5Dwrite(dataset.get(), Hdf5Type<T>::memory(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data),
        "cannot write dataset " + where(parent, name));
  }
  return dataset;
}

template Hdf5Handle write_dataset<double>(hid_t, const std::string&, const Dims&, const double*);
template Hdf5Handle write_dataset<std::int64_t>(hid_t, const std::string&, const Dims&,
                                                const std::int64_t*);
template Hdf5Handle write_dataset<int>(hid_t, const std::string&, const Dims&, const int*);
template Hdf5Handle write_dataset<std::uint8_t>(hid_t, const std::string&, const Dims&,
                                                const std::uint8_t*);

std::vector<double> flatten(const std::vector<Vec3>& vectors) {
  std::vector<double> flat;
  flat.reserve(3 * vectors.size());
  for (const Vec3& v : vectors) flat.insert(flat.end(), {v.x(), v.y(), v.z()});
  return flat;
}

Hdf5Handle write_vec3_array(hid_t parent, const std::string& name,
                            const std::vector<Vec3>& vectors) {
  const std::vector<double> flat = flatten(vectors);
  return write_dataset(parent, name, Dims{vectors.size(), 3}, flat.data());
}

Hdf5Handle write_bool(hid_t parent, const std::string& name, bool value) {
  Hdf5Handle type =
      checked_handle(H5Tenum_create(H5T_NATIVE_INT8), H5Tclose, "cannot create the boolean type");
  const std::int8_t false_value = 0;
  const std::int8_t true_value = 1;
  check_status(H5Tenum_insert(type.get(), "FALSE", &false_value), "cannot define FALSE");
  check_status(H5Tenum_insert(type.get(), "TRUE", &true_value), "cannot define TRUE");
  Hdf5Handle space = create_dataspace({});
  Hdf5Handle dataset = create_dataset(parent, name, type.get(), space.get());
  const std::int8_t stored = value ? true_value : false_value;
  check_status(H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &stored),
               "cannot write dataset " + where(parent, name));
  return dataset;
}

Hdf5Handle write_string(hid_t parent, const std::string& name, const std::string& value) {
  Hdf5Handle type = variable_string_type(H5T_CSET_UTF8);
  Hdf5Handle space = create_dataspace({});
  Hdf5Handle dataset = create_dataset(parent, name, type.get(), space.get());
  const char* pointer = value.c_str();
  check_status(H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &pointer),
               "cannot write dataset " + where(parent, name));
  return dataset;
}

Hdf5Handle write_strings(hid_t parent, const std::string& name,
                         const std::vector<std::string>& values) {
  Hdf5Handle type = variable_string_type(H5T_CSET_UTF8);
  Hdf5Handle space = create_dataspace({values.size()});
  Hdf5Handle dataset = create_dataset(parent, name, type.get(), space.get());
  if (!values.empty()) {
    const std::vector<const char*> pointers = c_strings(values);
    check_status(
        H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, pointers.data()),
        "cannot write dataset " + where(parent, name));
  }
  return dataset;
}

template <class T>
void write_attribute(hid_t object, const std::string& name, T value) {
  write_attribute_raw(object, name, Hdf5Type<T>::file(), Hdf5Type<T>::memory(), {}, &value);
}

template <class T>
void write_attribute(hid_t object, const std::string& name, const std::vector<T>& values) {
  write_attribute_raw(object, name, Hdf5Type<T>::file(), Hdf5Type<T>::memory(), {values.size()},
                      values.data());
}

template void write_attribute<double>(hid_t, const std::string&, double);
template void write_attribute<std::int64_t>(hid_t, const std::string&, std::int64_t);
template void write_attribute<int>(hid_t, const std::string&, int);
template void write_attribute<double>(hid_t, const std::string&, const std::vector<double>&);
template void write_attribute<std::int64_t>(hid_t, const std::string&,
                                            const std::vector<std::int64_t>&);
template void write_attribute<int>(hid_t, const std::string&, const std::vector<int>&);

void write_string_attribute(hid_t object, const std::string& name, const std::string& value) {
  Hdf5Handle type = variable_string_type(H5T_CSET_ASCII);
  const char* pointer = value.c_str();
  write_attribute_raw(object, name, type.get(), type.get(), {}, &pointer);
}

void write_fixed_string_attribute(hid_t object, const std::string& name, const std::string& value) {
  Hdf5Handle type = fixed_string_type(value.size() + 1);
  write_attribute_raw(object, name, type.get(), type.get(), {}, value.c_str());
}

void write_fixed_string_attribute(hid_t object, const std::string& name,
                                  const std::vector<std::string>& values) {
  std::size_t width = 1;
  for (const std::string& value : values) width = std::max(width, value.size() + 1);
  std::vector<char> buffer(values.size() * width, '\0');
  for (std::size_t i = 0; i < values.size(); ++i) {
    std::copy(values[i].begin(), values[i].end(), buffer.begin() + static_cast<long>(i * width));
  }
  Hdf5Handle type = fixed_string_type(width);
  write_attribute_raw(object, name, type.get(), type.get(), {values.size()}, buffer.data());
}

}  // namespace crater::io
