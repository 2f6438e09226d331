// summary.json: the headline numbers of a run as a crater.v1.RunSummary in protobuf's JSON
// mapping, so that the server and Python clients read it with the same schema.
#pragma once

#include <string>

#include "crater/run_result.hpp"

namespace crater {

// Pretty-printed, every field present (zeros included), snake_case keys with units in their
// names ("penetration_depth_m"). int64 counts are JSON strings, as protobuf's mapping has it.
std::string summary_json(const RunResult& result);

}  // namespace crater
