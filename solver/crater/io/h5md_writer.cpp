#include "crater/io/h5md_writer.hpp"

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "crater/files/atomic_output.hpp"
#include "crater/files/h5md_units.hpp"
#include "crater/files/run_summary.hpp"
#include "crater/io/h5md_element.hpp"
#include "crater/io/hdf5_error.hpp"
#include "crater/io/hdf5_file.hpp"
#include "crater/io/hdf5_write.hpp"
#include "crater/io/result_layout.hpp"
#include "crater/io/xdmf_views.hpp"

namespace crater::io {
namespace {

using namespace crater::units;  // H5MD unit strings

std::string join(const std::vector<std::string>& lines, const char* separator) {
  std::string joined;
  for (const std::string& line : lines) {
    if (!joined.empty()) joined += separator;
    joined += line;
  }
  return joined;
}

void write_metadata(hid_t file, const std::string& engine_version) {
  Hdf5Handle h5md = create_group(file, "h5md");
  write_attribute(h5md.get(), "version", std::vector<int>{1, 1});
  Hdf5Handle author = create_group(h5md.get(), "author");
  write_fixed_string_attribute(author.get(), "name", "crater");
  Hdf5Handle creator = create_group(h5md.get(), "creator");
  write_fixed_string_attribute(creator.get(), "name", "crater");
  write_fixed_string_attribute(creator.get(), "version", engine_version);
  // The `unit` attributes below follow the units module, which H5MD asks to declare.
  Hdf5Handle modules = create_group(h5md.get(), "modules");
  Hdf5Handle units = create_group(modules.get(), "units");
  write_attribute(units.get(), "version", std::vector<int>{1, 0});
  write_string_attribute(units.get(), "system", "SI");
}

// ---- /particles/bed -------------------------------------------------------------------

// One frame's vectors in reference grain order.
std::vector<double> frame_vectors(const std::vector<Vec3>& vectors, const GrainFrame& frame) {
  if (frame.order.empty()) return flatten(vectors);
  std::vector<double> flat;
  flat.reserve(3 * frame.order.size());
  for (std::size_t i : frame.order) {
    flat.insert(flat.end(), {vectors[i].x(), vectors[i].y(), vectors[i].z()});
  }
  return flat;
}

void write_grain_series(hid_t element, const RunResult& result, const ResultLayout& layout,
                        std::vector<Vec3> ParticleSnapshot::*field, const char* unit) {
  Hdf5Handle value = create_series_dataset<double>(element, "value", layout.grain_frames.size(),
                                                   {layout.grains, 3});
  set_unit(value.get(), unit);
  for (std::size_t k = 0; k < layout.grain_frames.size(); ++k) {
    const GrainFrame& frame = layout.grain_frames[k];
    const std::vector<double> data = frame_vectors(result.snapshots[frame.snapshot].*field, frame);
    write_frame(value.get(), k, data.data());
  }
}

void write_particles(hid_t file, const RunResult& result, const ResultLayout& layout) {
  if (layout.grain_frames.empty()) return;
  Hdf5Handle particles = create_group(file, "particles");
  Hdf5Handle bed = create_group(particles.get(), "bed");
  if (!layout.snapshot_warnings.empty()) {
    write_string_attribute(bed.get(), "warning", join(layout.snapshot_warnings, "\n"));
  }
  Hdf5Handle box = create_group(bed.get(), "box");
  write_attribute(box.get(), "dimension", 3);
  write_fixed_string_attribute(box.get(), "boundary",
                               std::vector<std::string>{"none", "none", "none"});

  std::vector<std::int64_t> step;
  std::vector<double> time;
  for (const GrainFrame& frame : layout.grain_frames) {
    step.push_back(result.snapshots[frame.snapshot].step);
    time.push_back(result.snapshots[frame.snapshot].time);
  }
  Hdf5Handle position = create_time_element(bed.get(), "position", step, time);
  write_grain_series(position.get(), result, layout, &ParticleSnapshot::position, kMetre);
  Hdf5Handle velocity = create_linked_time_element(bed.get(), "velocity", position.get());
  write_grain_series(velocity.get(), result, layout, &ParticleSnapshot::velocity, kSpeed);

  // The first written frame defines the grain order, so its ids and radii hold for all.
  const ParticleSnapshot& reference = result.snapshots[layout.grain_frames.front().snapshot];
  Hdf5Handle radius = write_vector(bed.get(), "radius", reference.radius);
  set_unit(radius.get(), kMetre);
  write_vector(bed.get(), "id", reference.id);
}

// ---- /observables -----------------------------------------------------------------------

void write_vector_series(hid_t element, const std::vector<Vec3>& samples, const char* unit) {
  Hdf5Handle value = create_series_dataset<double>(element, "value", samples.size(), {3});
  set_unit(value.get(), unit);
  const std::vector<double> flat = flatten(samples);
  write_frames(value.get(), 0, samples.size(), flat.data());
}

void write_projectile(hid_t observables, const KinematicsSeries& k) {
  Hdf5Handle projectile = create_group(observables, "projectile");
  Hdf5Handle position = create_time_element(projectile.get(), "position", k.step, k.time);
  write_vector_series(position.get(), k.position, kMetre);
  const struct {
    const char* name;
    const std::vector<Vec3>* samples;
    const char* unit;
  } linked[] = {{"velocity", &k.velocity, kSpeed},
                {"acceleration", &k.acceleration, kAcceleration},
                {"angular_velocity", &k.angular_velocity, kAngularSpeed},
                {"contact_force", &k.contact_force, kNewton}};
  for (const auto& series : linked) {
    Hdf5Handle element = create_linked_time_element(projectile.get(), series.name, position.get());
    write_vector_series(element.get(), *series.samples, series.unit);
  }
}

// Geometry of a cell-centred grid: cell (0,0) has its lower corner at `origin`.
void write_grid_attributes(hid_t group, const Grid2D& grid, const char* axis_u,
                           const char* axis_v) {
  write_attribute(group, "origin", std::vector<double>{grid.origin_u, grid.origin_v});
  write_attribute(group, "cell_size", grid.cell);
  write_attribute(group, "shape", std::vector<int>{grid.ny, grid.nx});  // dataset order
  write_fixed_string_attribute(group, "axes", std::vector<std::string>{axis_u, axis_v});
  write_string_attribute(group, "length_unit", kMetre);
}

template <class T>
void write_grid_frames(hid_t element, const std::string& name,
                       const std::vector<std::vector<T>>& frames, const Grid2D& grid,
                       const char* unit) {
  const Dims frame_dims{static_cast<hsize_t>(grid.ny), static_cast<hsize_t>(grid.nx)};
  Hdf5Handle dataset = create_series_dataset<T>(element, name, frames.size(), frame_dims);
  if (unit != nullptr) set_unit(dataset.get(), unit);
  for (std::size_t k = 0; k < frames.size(); ++k) write_frame(dataset.get(), k, frames[k].data());
}

void write_temperature(hid_t observables, const TemperatureSlices& t, const ResultLayout& layout) {
  Hdf5Handle slice = create_time_element(observables, "granular_temperature_slice", t.step, t.time);
  write_grid_attributes(slice.get(), t.grid, "x", "y");
  write_attribute(slice.get(), "plane_z", t.plane_z);
  write_attribute(slice.get(), "thickness", t.grid.cell);
  write_string_attribute(slice.get(), "description",
                         "granular temperature |u'|^2/3 on the x-y plane through the projectile "
                         "axis, cells one cell_size thick in z centred on plane_z; 0 in empty "
                         "cells; value[frame][j][i] is cell (i along x, j along y)");
  write_grid_frames(slice.get(), "value", t.theta, t.grid, kSpeedSquared);
  if (layout.temperature_counts) {
    write_grid_frames<int>(slice.get(), "grain_count", t.grain_count, t.grid, nullptr);
  }
}

void write_height_maps(hid_t observables, const HeightMaps& maps, const ResultLayout& layout) {
  Hdf5Handle group = create_group(observables, "height_map");
  write_grid_attributes(group.get(), maps.grid, "x", "z");
  write_string_attribute(group.get(), "description",
                         "free-surface height y (top of the highest grain) per x-z column "
                         "cell; NaN where a cell holds no grain; [j][i] is cell (i along x, j "
                         "along z)");
  const Dims dims{static_cast<hsize_t>(maps.grid.ny), static_cast<hsize_t>(maps.grid.nx)};
  if (layout.height_initial) {
    set_unit(write_dataset(group.get(), "initial", dims, maps.initial.data()).get(), kMetre);
  }
  if (layout.height_final) {
    set_unit(write_dataset(group.get(), "final", dims, maps.final.data()).get(), kMetre);
  }
}

void write_crater_profile(hid_t observables, const CraterProfile& profile) {
  Hdf5Handle group = create_group(observables, "crater_profile");
  write_string_attribute(group.get(), "description",
                         "azimuthal average of final minus initial surface height about the "
                         "projectile axis, at bin-centre radii");
  set_unit(write_vector(group.get(), "radius", profile.radius).get(), kMetre);
  set_unit(write_vector(group.get(), "height_change", profile.height_change).get(), kMetre);
  // The axis of the rings (x, z), so that an off-centre impact's profile can be located.
  const std::vector<double> centre{profile.centre_x, profile.centre_z};
  set_unit(write_vector(group.get(), "centre", centre).get(), kMetre);
}

void write_number(hid_t group, const char* name, double value, const char* unit) {
  Hdf5Handle dataset = write_scalar(group, name, value);
  if (unit != nullptr) set_unit(dataset.get(), unit);
}

// /observables/summary: the entries of summary_entries (files/run_summary.hpp), named as the
// proto's fields, so summary.json and this group carry the same names; ModelUsed's in a
// subgroup model/.
void write_summary_entry(hid_t group, const std::string& name, const SummaryEntry& entry) {
  std::visit(
      [&](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        Hdf5Handle dataset;
        if constexpr (std::is_same_v<T, bool>) {
          dataset = write_bool(group, name, v);
        } else if constexpr (std::is_same_v<T, std::string>) {
          dataset = write_string(group, name, v);
        } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
          dataset = write_strings(group, name, v);
        } else if constexpr (std::is_same_v<T, std::vector<double>>) {
          dataset = write_vector(group, name, v);
        } else {
          dataset = write_scalar(group, name, v);
        }
        if (entry.unit != nullptr) set_unit(dataset.get(), entry.unit);
      },
      entry.value);
}

void write_summary(hid_t observables, const RunResult& result) {
  Hdf5Handle group = create_group(observables, "summary");
  Hdf5Handle model;
  for (const SummaryEntry& entry : summary_entries(result)) {
    const auto dot = entry.name.find('.');
    if (dot == std::string::npos) {
      write_summary_entry(group.get(), entry.name, entry);
      continue;
    }
    if (!model.valid()) model = create_group(group.get(), entry.name.substr(0, dot));
    write_summary_entry(model.get(), entry.name.substr(dot + 1), entry);
  }
}

void write_observables(hid_t file, const RunResult& result, const ResultLayout& layout) {
  Hdf5Handle observables = create_group(file, "observables");
  if (layout.kinematics) write_projectile(observables.get(), result.kinematics);
  if (layout.temperature) write_temperature(observables.get(), result.temperature, layout);
  write_height_maps(observables.get(), result.height_maps, layout);
  if (layout.crater_profile) write_crater_profile(observables.get(), result.crater_profile);
  write_summary(observables.get(), result);
}

// ---- /parameters ------------------------------------------------------------------------

void write_parameters(hid_t file, const RunResult& result, const ResultLayout& layout) {
  Hdf5Handle group = create_group(file, "parameters");
  const hid_t g = group.get();
  write_string(g, "spec_json", result.spec_json);
  write_string(g, "engine_version", result.engine_version);
  std::vector<std::string> warnings = result.warnings;
  warnings.insert(warnings.end(), layout.warnings.begin(), layout.warnings.end());
  write_strings(g, "warnings", warnings);
  write_number(g, "packing_fraction", result.packing_fraction, nullptr);
  write_number(g, "bed_height", result.bed_height, kMetre);
  write_number(g, "container_diameter", result.container_diameter, kMetre);
  write_number(g, "projectile_diameter", result.projectile_diameter, kMetre);
  write_number(g, "projectile_mass", result.projectile_mass, "kg");
}

void write_file(const std::filesystem::path& path, const RunResult& result,
                const ResultLayout& layout) {
  Hdf5Handle file = create_file(path);
  write_metadata(file.get(), result.engine_version);
  write_particles(file.get(), result, layout);
  write_observables(file.get(), result, layout);
  write_parameters(file.get(), result, layout);
  write_xdmf_views(file.get(), result, layout);
  check_status(file.close(), "cannot close (flush) '" + path.string() + "'");
}

}  // namespace

void write_result_h5md(const std::filesystem::path& h5_path, const crater::RunResult& result) {
  const ResultLayout layout = plan_result_layout(result);
  {
    AtomicOutput output(h5_path);
    try {
      Hdf5ErrorSilencer silence;
      write_file(output.temporary_path(), result, layout);
      output.commit();
    } catch (const std::exception& error) {
      throw std::runtime_error("cannot write result file '" + h5_path.string() +
                               "': " + error.what());
    }
  }
  write_result_xdmf(h5_path, result);
}

}  // namespace crater::io
