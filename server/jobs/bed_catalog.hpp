// The prepared beds of the bed cache, as ListBeds reports them. The daemon never opens a bed's
// HDF5 file: crater-solve writes a JSON sidecar next to each (<bed_cache>/<bed hash>.json, a
// crater.v1.BedInfo) that describes it.
#pragma once

#include <filesystem>
#include <optional>
#include <vector>

#include "crater/v1/service.pb.h"

namespace craterd {

// The bed a sidecar describes; nullopt when it is unreadable, names another hash than its file
// name, or its bed file (<hash>.h5) is missing.
std::optional<crater::v1::Bed> ReadBedSidecar(const std::filesystem::path& sidecar);

// Every ready bed in the cache, newest first (then by hash). A missing cache is empty.
std::vector<crater::v1::Bed> ListPreparedBeds(const std::filesystem::path& bed_cache);

}  // namespace craterd
