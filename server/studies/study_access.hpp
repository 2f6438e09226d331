// What a caller may see and do with a study, shared by the gRPC StudyService and the web
// dashboard so that the two front ends apply one rule: the id checked before it reaches the
// store, owners see and cancel their own studies and admins every study (MayAccess, as for
// jobs), and the fields the store does not keep (member counters, last_seq) filled in.
#pragma once

#include <grpcpp/support/status.h>

#include <string>

#include "crater/v1/study.pb.h"
#include "server/config/craterd_config.pb.h"
#include "server/store/study_store.hpp"
#include "server/studies/study_monitor.hpp"

namespace craterd {

// INVALID_ARGUMENT unless the id is 16 lowercase hex digits.
grpc::Status CheckStudyId(const std::string& study_id);

// The member counters and last_seq of a stored study.
void AddLiveFields(StudyStore& studies, crater::v1::Study& study);

// The study as user may see it, with its live fields: INVALID_ARGUMENT for a malformed id,
// NOT_FOUND when there is none, PERMISSION_DENIED for another user's study.
grpc::Status VisibleStudy(StudyStore& studies, const crater::server::User& user,
                          const std::string& study_id, crater::v1::Study* study);

// Asks for a visible study's cancellation by user: queued members end at once, running ones
// are asked to stop. FAILED_PRECONDITION when the study has ended already.
grpc::Status CancelVisibleStudy(StudyStore& studies, StudyMonitor& monitor,
                                const crater::server::User& user, const crater::v1::Study& study);

}  // namespace craterd
