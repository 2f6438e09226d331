#include "server/jobs/job_access.hpp"

#include <utility>

#include "server/jobs/auth.hpp"
#include "server/jobs/request_validation.hpp"

namespace craterd {

grpc::Status VisibleStoredJob(JobStore& store, const crater::server::User& user,
                              const std::string& job_id, crater::v1::Job* job) {
  using grpc::Status;
  using grpc::StatusCode;
  if (Status s = CheckJobId(job_id); !s.ok()) return s;
  auto found = store.Get(job_id);
  if (!found) return Status(StatusCode::NOT_FOUND, "job_id: no job " + job_id);
  if (!MayAccess(user, found->owner())) {
    return Status(StatusCode::PERMISSION_DENIED,
                  "job_id: job " + job_id + " belongs to another user");
  }
  *job = std::move(*found);
  return Status::OK;
}

}  // namespace craterd
