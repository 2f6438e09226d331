#include "server/studies/study_access.hpp"

#include "server/common/job_state.hpp"
#include "server/jobs/auth.hpp"
#include "server/jobs/job_id.hpp"
#include "server/studies/study_table.hpp"

namespace craterd {
namespace {

using grpc::Status;
using grpc::StatusCode;

}  // namespace

Status CheckStudyId(const std::string& id) {
  if (id.empty()) return Status(StatusCode::INVALID_ARGUMENT, "study_id: required");
  if (!IsValidJobId(id))
    return Status(StatusCode::INVALID_ARGUMENT, "study_id: must be 16 lowercase hex digits");
  return Status::OK;
}

void AddLiveFields(StudyStore& studies, crater::v1::Study& study) {
  FillMemberCounts(studies.Members(study.id()), study);
  study.set_last_seq(studies.LastSeq(study.id()));
}

Status VisibleStudy(StudyStore& studies, const crater::server::User& user,
                    const std::string& study_id, crater::v1::Study* study) {
  if (Status s = CheckStudyId(study_id); !s.ok()) return s;
  auto found = studies.Get(study_id);
  if (!found) return Status(StatusCode::NOT_FOUND, "study_id: no study " + study_id);
  if (!MayAccess(user, found->owner())) {
    return Status(StatusCode::PERMISSION_DENIED,
                  "study_id: study " + study_id + " belongs to another user");
  }
  *study = std::move(*found);
  AddLiveFields(studies, *study);
  return Status::OK;
}

Status CancelVisibleStudy(StudyStore& studies, StudyMonitor& monitor,
                          const crater::server::User& user, const crater::v1::Study& study) {
  if (Ended(study.state())) {
    return Status(StatusCode::FAILED_PRECONDITION, "study " + study.id() + " has already ended (" +
                                                       crater::v1::JobState_Name(study.state()) +
                                                       ")");
  }
  studies.RequestCancel(study.id(), user.name());  // false: a cancel is under way already
  monitor.Update(study.id());  // cancels queued members at once, asks running ones to stop
  return Status::OK;
}

}  // namespace craterd
