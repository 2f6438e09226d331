// H5MD time-dependent elements: a group <name> holding `step` (int64 [variable]), `time`
// (float64 [variable], unit s) and one or more [variable][...] datasets such as `value`.
// The time dimension is extendible and chunked, as H5MD's [variable] shape asks, so tools
// that append to H5MD files can continue a series.
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

#include "crater/io/hdf5_handle.hpp"
#include "crater/io/hdf5_write.hpp"

namespace crater::io {

// Creates the element group with its own step and time datasets.
Hdf5Handle create_time_element(hid_t parent, const std::string& name,
                               const std::vector<std::int64_t>& step,
                               const std::vector<double>& time);

// Creates an element sampled at the same times as `source`: its step and time are hard
// links to the source's datasets (H5MD's way of saying "same sampling").
Hdf5Handle create_linked_time_element(hid_t parent, const std::string& name, hid_t source);

// Creates the dataset `name` of shape [frames][frame_dims...] inside an element; write it
// frame by frame with write_frame (so a frame of a million grains is the largest buffer).
template <class T>
Hdf5Handle create_series_dataset(hid_t element, const std::string& name, hsize_t frames,
                                 const Dims& frame_dims);

// Writes frames [first, first + count) of a dataset made by create_series_dataset; `data`
// holds those frames back to back.
template <class T>
void write_frames(hid_t dataset, hsize_t first, hsize_t count, const T* data);

template <class T>
void write_frame(hid_t dataset, hsize_t frame, const T* data) {
  write_frames(dataset, frame, 1, data);
}

}  // namespace crater::io
