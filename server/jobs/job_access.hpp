// Which job a caller may see, shared by the gRPC ImpactService and the web dashboard so that
// the two front ends apply one rule (as study_access does for studies): the id checked before
// it reaches the store, owners see their own jobs and admins every job (MayAccess).
#pragma once

#include <grpcpp/support/status.h>

#include <string>

#include "crater/v1/service.pb.h"
#include "server/config/craterd_config.pb.h"
#include "server/store/job_store.hpp"

namespace craterd {

// The stored job as user may see it: INVALID_ARGUMENT for a malformed id, NOT_FOUND when there
// is none, PERMISSION_DENIED for another user's job.
grpc::Status VisibleStoredJob(JobStore& store, const crater::server::User& user,
                              const std::string& job_id, crater::v1::Job* job);

}  // namespace craterd
