// A finished run's summary.json as the daemon reads it, for the job's outcome, GetResult and
// a study's table: fields a newer solver adds are ignored.
#pragma once

#include <filesystem>
#include <optional>

#include "crater/v1/summary.pb.h"

namespace craterd {

// nullopt when the file is missing or does not parse.
std::optional<crater::v1::RunSummary> ReadRunSummary(const std::filesystem::path& path);

}  // namespace craterd
