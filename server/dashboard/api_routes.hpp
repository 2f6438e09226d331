// The dashboard's data: JSON for state, Server-Sent Events for a job's log, result files as
// downloads, and the two state changes (login/logout and cancel), which are POST only.
//   POST /api/login   (form field token)   → session cookie, 303 to /
//   POST /api/logout                       → 303 to /login
//   GET  /api/jobs                         your jobs (admins: everyone's), newest first
//   GET  /api/jobs/ID                      one job, with its spec
//   GET  /api/jobs/ID/events               SSE; resumes after Last-Event-ID (or ?after=SEQ)
//   GET  /api/jobs/ID/files/NAME           result.h5, result.xmf, summary.json, crater.json
//   POST /api/jobs/ID/cancel
//   GET  /api/beds                         the prepared beds (shared by every user)
#pragma once

#include "server/dashboard/access.hpp"
#include "server/dashboard/event_stream.hpp"
#include "server/dashboard/http.hpp"
#include "server/jobs/job_layout.hpp"
#include "server/jobs/scheduler.hpp"
#include "server/jobs/submission_rate.hpp"

namespace craterd::dashboard {

struct ApiContext {
  Access& access;
  JobStore& store;
  Scheduler& scheduler;
  EventStreams& streams;
  JobLayout layout;
  std::string bed_cache;
  bool secure_cookie;             // HTTPS: the cookie gets the Secure attribute
  SubmissionRate& failed_logins;  // by client address
};

void AddApiRoutes(httplib::Server& server, ApiContext& context);

}  // namespace craterd::dashboard
