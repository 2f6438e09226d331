#include "server/dashboard/access.hpp"

#include "server/common/job_state.hpp"
#include "server/jobs/job_access.hpp"
#include "server/jobs/log_state.hpp"
#include "server/studies/study_access.hpp"

namespace craterd::dashboard {

Verdict VerdictOf(const grpc::Status& status) {
  switch (status.error_code()) {
    case grpc::StatusCode::OK:
      return {};
    case grpc::StatusCode::INVALID_ARGUMENT:
      return {400, status.error_message()};
    case grpc::StatusCode::PERMISSION_DENIED:
      return {403, status.error_message()};
    case grpc::StatusCode::NOT_FOUND:
      return {404, status.error_message()};
    case grpc::StatusCode::FAILED_PRECONDITION:
      return {409, status.error_message()};
    default:
      return {500, status.error_message()};
  }
}

std::string CookieValue(const httplib::Request& req, const std::string& name) {
  const std::string header = req.get_header_value("Cookie");
  std::size_t start = 0;
  while (start < header.size()) {
    std::size_t end = header.find(';', start);
    if (end == std::string::npos) end = header.size();
    std::size_t first = header.find_first_not_of(' ', start);
    if (first < end && header.compare(first, name.size() + 1, name + "=") == 0) {
      return header.substr(first + name.size() + 1, end - first - name.size() - 1);
    }
    start = end + 1;
  }
  return "";
}

const crater::server::User* Access::Caller(const httplib::Request& req) const {
  const std::string session = CookieValue(req, kSessionCookie);
  return session.empty() ? nullptr : sessions_.UserOf(session);
}

Verdict Access::VisibleJob(const crater::server::User& user, const std::string& job_id,
                           crater::v1::Job* job, LiveStatus* live) const {
  if (Verdict v = VerdictOf(VisibleStoredJob(store_, user, job_id, job)); !v.ok()) return v;
  *live = Refresh(*job);
  return {};
}

Verdict Access::VisibleStudy(const crater::server::User& user, const std::string& study_id,
                             crater::v1::Study* study) const {
  return VerdictOf(craterd::VisibleStudy(studies_, user, study_id, study));
}

LiveStatus Access::Refresh(crater::v1::Job& job) const {
  if (Ended(job.state())) {
    live_.Forget(job.id());
    return {};
  }
  LiveStatus live = live_.Update(job.id());
  job.set_last_seq(live.last_seq);
  if (live.terminal) ShowTerminalEvent(*live.terminal, job);
  return live;
}

bool Access::EndedInStore(const std::string& job_id) const {
  const auto job = store_.Get(job_id);
  return !job || Ended(job->state());
}

}  // namespace craterd::dashboard
