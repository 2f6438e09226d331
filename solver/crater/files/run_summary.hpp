// The summary of one run, listed once: each entry carries the name of its field in
// crater.v1.RunSummary (proto/crater/v1/summary.proto; "model.<name>" for ModelUsed's), its value
// and its H5MD unit. summary.json (spec/summary_json.cpp, through the proto) and the result
// file's /observables/summary group (io/h5md_writer.cpp) are both written from this list, so the
// two carry the same names and values by construction.
#pragma once

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "crater/state/run_result.hpp"

namespace crater {

using SummaryValue = std::variant<double, std::int64_t, bool, std::string, std::vector<double>,
                                  std::vector<std::string>>;

struct SummaryEntry {
  std::string name;  // the proto field's name; "model.<name>" inside ModelUsed
  SummaryValue value;
  const char* unit = nullptr;  // H5MD unit string; nullptr: dimensionless or not a quantity
};

// In the proto's field order.
std::vector<SummaryEntry> summary_entries(const RunResult& result);

}  // namespace crater
