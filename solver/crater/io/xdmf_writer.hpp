// XDMF 3 sidecar for a result file written by write_result_h5md, so ParaView opens the grains
// as a temporal collection of Polyvertex point sets (velocity, radius, id) and the
// granular-temperature slices as a temporal collection of one-cell-thick 3D rectilinear grids
// with cell data theta (and grain_count). Checked with ParaView 5.11's Xdmf3 readers (S, T)
// and its legacy XDMF reader. Data items point into the .h5 by its base name, at the
// per-frame views of xdmf_views.hpp, so the .h5/.xmf pair can be moved together.
#pragma once

#include <filesystem>

#include "crater/state/run_result.hpp"

namespace crater::io {

// The sidecar path for a result file: "<dir>/<stem>.xmf".
std::filesystem::path xdmf_path_for(const std::filesystem::path& h5_path);

// Writes xdmf_path_for(h5_path) atomically. `result` must be the one written to h5_path
// (write_result_h5md calls this after renaming the .h5 into place). Throws
// std::runtime_error on failure.
void write_result_xdmf(const std::filesystem::path& h5_path, const crater::RunResult& result);

}  // namespace crater::io
