// The dashboard's study data, beside the job routes (api_routes.hpp) and with the same rules: a
// user sees and cancels only their own studies (admins all), bad ids get 400/404, another
// user's study 403, and the one state change is a POST. The study logic is the gRPC side's:
// study_access for who may see what, study_table for the table (never computed here).
//   GET  /api/studies              your studies (admins: everyone's), newest first
//   GET  /api/studies/ID           one study with its members
//   GET  /api/studies/ID/table     GetStudyTable's table (runs; per point n, mean, sd, se)
//   GET  /api/studies/ID/study.h5  DownloadStudy's file (409 before the study has ended)
//   POST /api/studies/ID/cancel    CancelStudy
#pragma once

#include "server/dashboard/access.hpp"
#include "server/dashboard/http.hpp"
#include "server/store/study_store.hpp"
#include "server/studies/study_monitor.hpp"

namespace craterd::dashboard {

struct StudyRoutesContext {
  Access& access;
  StudyStore& studies;
  StudyMonitor& monitor;
};

void AddStudyRoutes(httplib::Server& server, StudyRoutesContext& context);

}  // namespace craterd::dashboard
