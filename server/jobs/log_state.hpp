// A job as its log shows it: the solver's terminal event is in the log a moment before the
// scheduler settles the job in the store, and what GetJob, ListJobs and the dashboard return must
// already be the end it records (its state, reason, finish time and, for SUCCEEDED with a result,
// the result's checksum the store will hold: events.proto's StateChange).
#pragma once

#include "crater/v1/events.pb.h"
#include "crater/v1/service.pb.h"

namespace craterd {

// Copies the terminal event's end into `job`.
void ShowTerminalEvent(const crater::v1::JobEvent& terminal, crater::v1::Job& job);

}  // namespace craterd
