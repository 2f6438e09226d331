// summary.json: the headline numbers of a run as a crater.v1.RunSummary in protobuf's JSON
// mapping, so that the server and Python clients read it with the same schema.
#pragma once

#include <string>

#include "crater/state/run_result.hpp"
#include "crater/v1/summary.pb.h"

namespace crater {

// Pretty-printed, every field present (zeros included), snake_case keys with units in their
// names ("penetration_depth_m").
std::string summary_json(const RunResult& result);

// The same numbers as a message (the event log's final summary event), filled from
// summary_entries (files/run_summary.hpp), the one list the result file's summary group is written
// from too.
v1::RunSummary summary_message(const RunResult& result);

}  // namespace crater
