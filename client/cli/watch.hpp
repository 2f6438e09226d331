// `crater watch`: follows a job's events in the live view until it ends. A dropped stream is
// resumed from the last seq received, after a growing pause (0.5 s, 1 s, 2 s, ... up to 8 s);
// when the server stays unreachable for kWatchAttempts tries in a row, it gives up with
// exit code 7. Returns 0, or 8/9 for a job that FAILED/was CANCELLED.
#pragma once

#include <string>

#include "session.hpp"

namespace crater_cli {

inline constexpr int kWatchAttempts = 6;

int watch(Session& s, const std::string& job_id);

}  // namespace crater_cli
