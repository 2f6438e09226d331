#include "crater/io/xdmf_views.hpp"

#include <cstdint>
#include <numeric>
#include <string>
#include <vector>

#include "crater/io/hdf5_error.hpp"
#include "crater/io/hdf5_write.hpp"

namespace crater::io {
namespace {

constexpr const char* kPositionValue = "/particles/bed/position/value";
constexpr const char* kVelocityValue = "/particles/bed/velocity/value";
constexpr const char* kThetaValue = "/observables/granular_temperature_slice/value";
constexpr const char* kGrainCountValue = "/observables/granular_temperature_slice/grain_count";

// A virtual dataset `name` of shape frame_dims that is frame `frame` of `source`
// ([frames][frame_dims...], same file).
void write_frame_view(hid_t parent, const std::string& name, hid_t file_type,
                      const std::string& source, std::size_t frames, std::size_t frame,
                      const Dims& frame_dims) {
  const std::string context = "cannot create the XDMF view '" + name + "' of '" + source + "'";
  Dims source_dims{frames};
  source_dims.insert(source_dims.end(), frame_dims.begin(), frame_dims.end());
  Hdf5Handle source_space = create_dataspace(source_dims);
  Dims start(source_dims.size(), 0);
  start[0] = frame;
  Dims count = source_dims;
  count[0] = 1;
  check_status(H5Sselect_hyperslab(source_space.get(), H5S_SELECT_SET, start.data(), nullptr,
                                   count.data(), nullptr),
               context);
  Hdf5Handle view_space = create_dataspace(frame_dims);
  Hdf5Handle dcpl = checked_handle(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, context);
  check_status(
      H5Pset_virtual(dcpl.get(), view_space.get(), ".", source.c_str(), source_space.get()),
      context);
  Hdf5Handle view = checked_handle(H5Dcreate2(parent, name.c_str(), file_type, view_space.get(),
                                              H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                                   H5Dclose, context);
}

std::string frame_name(std::size_t frame) { return "frame_" + std::to_string(frame); }

void write_grain_views(hid_t xdmf, const ResultLayout& layout) {
  Hdf5Handle grains = create_group(xdmf, "grains");
  std::vector<std::int64_t> index(layout.grains);
  std::iota(index.begin(), index.end(), std::int64_t{0});
  write_vector(grains.get(), "index", index);
  const std::size_t frames = layout.grain_frames.size();
  for (std::size_t k = 0; k < frames; ++k) {
    Hdf5Handle group = create_group(grains.get(), frame_name(k));
    for (const auto& [name, source] :
         {std::pair{"position", kPositionValue}, std::pair{"velocity", kVelocityValue}}) {
      write_frame_view(group.get(), name, H5T_IEEE_F64LE, source, frames, k, {layout.grains, 3});
    }
  }
}

void write_temperature_views(hid_t xdmf, const TemperatureSlices& t, const ResultLayout& layout) {
  Hdf5Handle temperature = create_group(xdmf, "granular_temperature");
  const Dims cells{static_cast<hsize_t>(t.grid.ny), static_cast<hsize_t>(t.grid.nx)};
  const std::size_t frames = t.step.size();
  for (std::size_t k = 0; k < frames; ++k) {
    Hdf5Handle group = create_group(temperature.get(), frame_name(k));
    write_frame_view(group.get(), "theta", H5T_IEEE_F64LE, kThetaValue, frames, k, cells);
    if (layout.temperature_counts) {
      write_frame_view(group.get(), "grain_count", H5T_STD_I32LE, kGrainCountValue, frames, k,
                       cells);
    }
  }
}

}  // namespace

std::string xdmf_grain_view_path(std::size_t frame, const std::string& field) {
  return "/xdmf/grains/" + frame_name(frame) + "/" + field;
}

std::string xdmf_temperature_view_path(std::size_t frame, const std::string& field) {
  return "/xdmf/granular_temperature/" + frame_name(frame) + "/" + field;
}

bool xdmf_shows_grains(const ResultLayout& layout) {
  return !layout.grain_frames.empty() && layout.grains > 0;
}

bool xdmf_shows_temperature(const RunResult& result, const ResultLayout& layout) {
  const Grid2D& grid = result.temperature.grid;
  return layout.temperature && !result.temperature.step.empty() && grid.nx > 0 && grid.ny > 0;
}

void write_xdmf_views(hid_t file, const RunResult& result, const ResultLayout& layout) {
  const bool grains = xdmf_shows_grains(layout);
  const bool temperature = xdmf_shows_temperature(result, layout);
  if (!grains && !temperature) return;
  Hdf5Handle xdmf = create_group(file, "xdmf");
  write_string_attribute(xdmf.get(), "description",
                         "per-frame views (HDF5 virtual datasets, no data of their own) of the "
                         "H5MD series, referenced by the XDMF sidecar");
  if (grains) write_grain_views(xdmf.get(), layout);
  if (temperature) write_temperature_views(xdmf.get(), result.temperature, layout);
}

}  // namespace crater::io
