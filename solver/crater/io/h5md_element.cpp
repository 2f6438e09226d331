#include "crater/io/h5md_element.hpp"

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "crater/io/hdf5_error.hpp"

namespace crater::io {
namespace {

// Chunks of about 1 MiB (HDF5's default chunk-cache size): whole frames of small series,
// slabs of grains for large snapshots.
constexpr hsize_t kTargetChunkBytes = hsize_t{1} << 20;

Dims series_chunk(hsize_t frames, const Dims& frame_dims, hsize_t element_bytes) {
  Dims chunk(frame_dims.size() + 1);
  std::copy(frame_dims.begin(), frame_dims.end(), chunk.begin() + 1);
  auto frame_bytes = [&] {
    return element_count(Dims(chunk.begin() + 1, chunk.end())) * element_bytes;
  };
  for (std::size_t d = 1; d < chunk.size() && frame_bytes() > kTargetChunkBytes; ++d) {
    const hsize_t rest = frame_bytes() / chunk[d];
    chunk[d] = std::max<hsize_t>(1, kTargetChunkBytes / rest);
  }
  chunk[0] =
      std::clamp<hsize_t>(kTargetChunkBytes / frame_bytes(), 1, std::max<hsize_t>(frames, 1));
  return chunk;
}

// Appends rather than "'" + path, which trips a GCC 12 -Wrestrict false positive.
std::string element_path(hid_t element) {
  std::string quoted = "'";
  quoted += object_path(element);
  quoted += '\'';
  return quoted;
}

}  // namespace

template <class T>
Hdf5Handle create_series_dataset(hid_t element, const std::string& name, hsize_t frames,
                                 const Dims& frame_dims) {
  const std::string context = "cannot create dataset '" + name + "' in " + element_path(element);
  Dims dims{frames};
  dims.insert(dims.end(), frame_dims.begin(), frame_dims.end());
  Dims max_dims = dims;
  Hdf5Handle dcpl = checked_handle(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, context);
  // A chunk dimension may not exceed a fixed zero extent: an empty frame (no grains, empty
  // grid) is stored contiguous and fixed instead.
  if (element_count(frame_dims) > 0) {
    max_dims[0] = H5S_UNLIMITED;
    const Dims chunk = series_chunk(frames, frame_dims, sizeof(T));
    check_status(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()), context);
  }
  Hdf5Handle space =
      checked_handle(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), max_dims.data()),
                     H5Sclose, context);
  return checked_handle(H5Dcreate2(element, name.c_str(), Hdf5Type<T>::file(), space.get(),
                                   H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                        H5Dclose, context);
}

template <class T>
void write_frames(hid_t dataset, hsize_t first, hsize_t count, const T* data) {
  const std::string context = "cannot write frames " + std::to_string(first) + "+" +
                              std::to_string(count) + " of " + element_path(dataset);
  Hdf5Handle file_space = checked_handle(H5Dget_space(dataset), H5Sclose, context);
  const int rank = H5Sget_simple_extent_ndims(file_space.get());
  if (rank < 1) throw_hdf5_error(context);
  Dims dims(static_cast<std::size_t>(rank));
  check_status(H5Sget_simple_extent_dims(file_space.get(), dims.data(), nullptr), context);
  Dims start(dims.size(), 0);
  start[0] = first;
  Dims slab = dims;
  slab[0] = count;
  if (element_count(slab) == 0) return;
  check_status(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr,
                                   slab.data(), nullptr),
               context);
  Hdf5Handle memory_space = create_dataspace(slab);
  check_status(H5Dwrite(dataset, Hdf5Type<T>::memory(), memory_space.get(), file_space.get(),
                        H5P_DEFAULT, data),
               context);
}

template Hdf5Handle create_series_dataset<double>(hid_t, const std::string&, hsize_t, const Dims&);
template Hdf5Handle create_series_dataset<std::int64_t>(hid_t, const std::string&, hsize_t,
                                                        const Dims&);
template Hdf5Handle create_series_dataset<int>(hid_t, const std::string&, hsize_t, const Dims&);
template void write_frames<double>(hid_t, hsize_t, hsize_t, const double*);
template void write_frames<std::int64_t>(hid_t, hsize_t, hsize_t, const std::int64_t*);
template void write_frames<int>(hid_t, hsize_t, hsize_t, const int*);

namespace {

// A [variable] 1D series written at once (step or time).
template <class T>
Hdf5Handle write_series_axis(hid_t element, const std::string& name, const std::vector<T>& values) {
  Hdf5Handle dataset = create_series_dataset<T>(element, name, values.size(), {});
  write_frames(dataset.get(), 0, values.size(), values.data());
  return dataset;
}

}  // namespace

Hdf5Handle create_time_element(hid_t parent, const std::string& name,
                               const std::vector<std::int64_t>& step,
                               const std::vector<double>& time) {
  Hdf5Handle element = create_group(parent, name);
  write_series_axis(element.get(), "step", step);
  Hdf5Handle time_dataset = write_series_axis(element.get(), "time", time);
  set_unit(time_dataset.get(), "s");
  return element;
}

Hdf5Handle create_linked_time_element(hid_t parent, const std::string& name, hid_t source) {
  Hdf5Handle element = create_group(parent, name);
  for (const char* axis : {"step", "time"}) {
    check_status(H5Lcreate_hard(source, axis, element.get(), axis, H5P_DEFAULT, H5P_DEFAULT),
                 "cannot link '" + std::string(axis) + "' of " + element_path(element.get()));
  }
  return element;
}

}  // namespace crater::io
