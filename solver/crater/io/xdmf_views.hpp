// Frame-by-frame views of the H5MD series, for the XDMF sidecar.
//
// ParaView's Xdmf3 readers (what it picks for .xmf by default) skip arrays given as XDMF
// HyperSlab DataItems ("Skipping unrecognized array type [None]": the array type is looked up
// before the slab is resolved; checked with ParaView 5.11), so the sidecar cannot select
// frame k of value[frames][N][3] itself. Instead the result file holds under /xdmf one HDF5
// virtual dataset per frame that maps onto that frame of the H5MD dataset (no data copied;
// the mapping names the file as ".", so it survives renames), plus the Polyvertex
// connectivity 0..N-1 without which the Xdmf3 reader makes no point cells.
#pragma once

#include <hdf5.h>

#include <cstddef>
#include <string>

#include "crater/io/result_layout.hpp"
#include "crater/state/run_result.hpp"

namespace crater::io {

inline constexpr const char* kXdmfGrainIndexPath = "/xdmf/grains/index";

// "/xdmf/grains/frame_<k>/<field>" for field position or velocity.
std::string xdmf_grain_view_path(std::size_t frame, const std::string& field);

// "/xdmf/granular_temperature/frame_<k>/<field>" for field theta or grain_count.
std::string xdmf_temperature_view_path(std::size_t frame, const std::string& field);

// Whether the sidecar shows grains / temperature slices (and so whether views exist).
bool xdmf_shows_grains(const ResultLayout& layout);
bool xdmf_shows_temperature(const RunResult& result, const ResultLayout& layout);

// Writes the /xdmf group into an open result file whose H5MD datasets follow `layout`.
void write_xdmf_views(hid_t file, const RunResult& result, const ResultLayout& layout);

}  // namespace crater::io
