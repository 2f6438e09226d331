// Who is asking and what they may see, for every dashboard request: the session cookie names
// the user (Sessions); a user sees and cancels only their own jobs and studies, admins every
// one: the gRPC API's own checks (job_access, study_access), so both front ends apply one rule
// and refuse with the same messages. Job ids are checked before they become a path component.
#pragma once

#include <grpcpp/support/status.h>

#include <string>

#include "crater/v1/service.pb.h"
#include "crater/v1/study.pb.h"
#include "server/dashboard/http.hpp"
#include "server/dashboard/live_status.hpp"
#include "server/dashboard/sessions.hpp"
#include "server/store/job_store.hpp"
#include "server/store/study_store.hpp"

namespace craterd::dashboard {

inline constexpr const char* kSessionCookie = "crater_session";

// An HTTP status and why (for a refused request).
struct Verdict {
  int status = 200;
  std::string message;
  bool ok() const { return status == 200; }
};

// The gRPC API's refusal as HTTP: INVALID_ARGUMENT 400, PERMISSION_DENIED 403, NOT_FOUND 404,
// FAILED_PRECONDITION 409, anything else 500.
Verdict VerdictOf(const grpc::Status& status);

class Access {
 public:
  Access(Sessions& sessions, JobStore& store, LiveStatusBoard& live, StudyStore& studies)
      : sessions_(sessions), store_(store), live_(live), studies_(studies) {}

  // The user of the request's session cookie, or nullptr.
  const crater::server::User* Caller(const httplib::Request& req) const;
  // The job id of the URL as user may see it: 400 for a malformed id, 404 when there is no
  // such job, 403 for another user's job. A running job's state, last_seq and live progress
  // come from its log (the solver's terminal event before the scheduler settled it).
  Verdict VisibleJob(const crater::server::User& user, const std::string& job_id,
                     crater::v1::Job* job, LiveStatus* live) const;
  // The study of the URL as user may see it, with its member counters and last_seq: 400, 403
  // or 404 as for jobs.
  Verdict VisibleStudy(const crater::server::User& user, const std::string& study_id,
                       crater::v1::Study* study) const;
  // The store's current view (at stream heartbeats).
  bool EndedInStore(const std::string& job_id) const;
  // Fills last_seq and a terminal state of a job that has not ended in the store.
  LiveStatus Refresh(crater::v1::Job& job) const;

  Sessions& sessions() const { return sessions_; }

 private:
  Sessions& sessions_;
  JobStore& store_;
  LiveStatusBoard& live_;
  StudyStore& studies_;
};

// The value of one cookie of the request, or "".
std::string CookieValue(const httplib::Request& req, const std::string& name);

}  // namespace craterd::dashboard
