// crater.json: the crater's shape for the web dashboard, which cannot read result.h5 (the
// daemon never links HDF5): the height change (final minus initial surface) on the height-map
// grid and its azimuthal profile. The same numbers are in result.h5 under /observables.
#pragma once

#include <string>

#include "crater/state/run_result.hpp"

namespace crater {

// {"grid": {"nx", "nz", "origin_x_m", "origin_z_m", "cell_m"},
//  "height_change_m": [nz * nx values, row-major in z; null where a cell holds no grain],
//  "profile": {"radius_m": [...], "height_change_m": [...]}}
std::string crater_map_json(const HeightMaps& maps, const CraterProfile& profile);

}  // namespace crater
