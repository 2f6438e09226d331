// The dashboard's JSON: jobs (with their live progress), prepared beds, events and studies,
// built as google.protobuf.Struct or printed from the gRPC API's own messages, so that
// protobuf's JSON printer does the quoting and escaping.
#pragma once

#include <string>
#include <vector>

#include "crater/v1/service.pb.h"
#include "crater/v1/study.pb.h"
#include "server/config/craterd_config.pb.h"
#include "server/dashboard/live_status.hpp"

namespace craterd::dashboard {

// A job row: id, owner, kind, state, reason, scene (the spec's name), grains, times (Unix
// seconds, 0 when unset), last_seq, bed_hash, and for a running job phase, fraction_done,
// eta_seconds, step (−1 when unknown). spec_json only when with_spec.
std::string JobJson(const crater::v1::Job& job, const LiveStatus& live, bool with_spec);
// {"jobs": [...rows without spec...], "user": name, "admin": bool}
std::string JobListJson(const std::vector<std::pair<crater::v1::Job, LiveStatus>>& jobs,
                        const crater::server::User& user);
std::string BedsJson(const std::vector<crater::v1::Bed>& beds);
// The event in protobuf's JSON mapping (snake_case names; 64-bit integers are strings).
std::string EventJson(const crater::v1::JobEvent& event);
// Studies as the gRPC API returns them (snake_case names; enums by name; 64-bit integers and
// timestamps as strings). The list leaves out each study's definition (study_json): the page
// polls it.
std::string StudyJson(const crater::v1::Study& study);
std::string StudyListJson(std::vector<crater::v1::Study> studies);
// GetStudyTable's message: runs, and per point n and mean, sd, se of every observable.
std::string StudyTableJson(const crater::v1::StudyTable& table);
// {"error": message}
std::string ErrorJson(const std::string& message);

}  // namespace craterd::dashboard
