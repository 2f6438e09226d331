// The result file of one impact run: H5MD 1.1 (HDF5) plus an XDMF sidecar for ParaView.
//
//   /h5md                       version [1,1], author, creator (engine version), units module
//   /particles/bed              position, velocity: {step,time,value[frames][N][3]};
//                               radius[N], id[N], box (dimension 3, boundary none)
//   /observables/projectile     position, velocity, acceleration, angular_velocity,
//                               contact_force: {step,time,value[samples][3]}
//   /observables/granular_temperature_slice
//                               {step,time,value[frames][ny][nx]}, grain_count (same shape)
//   /observables/height_map     initial, final [nz][nx]
//   /observables/crater_profile radius, height_change
//   /observables/summary        the run summary (files/run_summary.hpp): one dataset per field of
//                               crater.v1.RunSummary, named as the proto; model/ for ModelUsed
//   /parameters                 spec_json, engine_version, warnings, bed and projectile sizes
//   /xdmf                       per-frame views for the XDMF sidecar (see xdmf_views.hpp)
//
// Physical datasets carry an H5MD `unit` attribute; grids carry their geometry as
// attributes (origin, cell_size, axes, length_unit).
#pragma once

#include <filesystem>

#include "crater/io/xdmf_writer.hpp"
#include "crater/state/run_result.hpp"

namespace crater::io {

// Writes `h5_path` atomically (through "<h5_path>.tmp", renamed when complete), then the
// XDMF sidecar "<stem>.xmf" beside it. Parts of the result that are inconsistent (series of
// unequal length, snapshots with another grain count) are left out and listed in
// /parameters/warnings. Throws std::runtime_error naming the file when writing fails; no
// temporary file is left behind then (if only the sidecar fails, the complete .h5 stays).
// Uses serial HDF5 file access: call it from one rank; it needs no MPI_Init. The parallel
// HDF5 build is not thread-safe: no other thread may use HDF5 meanwhile.
void write_result_h5md(const std::filesystem::path& h5_path, const crater::RunResult& result);

}  // namespace crater::io
