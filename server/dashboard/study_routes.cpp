#include "server/dashboard/study_routes.hpp"

#include <filesystem>

#include "server/dashboard/responses.hpp"
#include "server/dashboard/views.hpp"
#include "server/studies/study_access.hpp"
#include "server/studies/study_table.hpp"

namespace craterd::dashboard {
namespace {

using crater::server::User;
using crater::v1::Study;
using httplib::Request;
using httplib::Response;

// As the job list: one page, newest first, capped (a page that polls needs no paging yet).
constexpr int kListedStudies = 200;

void ListStudies(const StudyRoutesContext& c, const Request& req, Response& res) {
  const User* user = Authenticated(c.access, req, res);
  if (!user) return;
  StudyPage page = c.studies.List(user->admin() ? "" : user->name(), kListedStudies, 0);
  for (Study& study : page.studies) AddLiveFields(c.studies, study);
  Json(res, StudyListJson(std::move(page.studies)));
}

// The study of the URL for its caller, or false after answering 400/401/403/404.
bool StudyOfUrl(const StudyRoutesContext& c, const Request& req, Response& res, const User** user,
                Study* study) {
  *user = Authenticated(c.access, req, res);
  if (!*user) return false;
  const Verdict v = c.access.VisibleStudy(**user, req.matches[1], study);
  if (!v.ok()) Refuse(res, v.status, v.message);
  return v.ok();
}

void GetStudy(const StudyRoutesContext& c, const Request& req, Response& res) {
  const User* user = nullptr;
  Study study;
  if (!StudyOfUrl(c, req, res, &user, &study)) return;
  for (const MemberRecord& m : c.studies.Members(study.id())) *study.add_members() = m.member;
  Json(res, StudyJson(study));
}

void GetStudyTable(const StudyRoutesContext& c, const Request& req, Response& res) {
  const User* user = nullptr;
  Study study;
  if (!StudyOfUrl(c, req, res, &user, &study)) return;
  Json(res, StudyTableJson(BuildStudyTable(study, c.studies.Members(study.id()))));
}

// The study's HDF5 file as DownloadStudy gives it (StudyMonitor::FileToServe).
void DownloadStudyFile(const StudyRoutesContext& c, const Request& req, Response& res) {
  const User* user = nullptr;
  Study study;
  if (!StudyOfUrl(c, req, res, &user, &study)) return;
  using Outcome = StudyMonitor::StudyFile::Outcome;
  const StudyMonitor::StudyFile file = c.monitor.FileToServe(study);
  if (file.outcome != Outcome::kReady)
    return Refuse(res, file.outcome == Outcome::kNotEnded ? 409 : 500, file.message);
  std::error_code size_error;
  const auto size = std::filesystem::file_size(file.path, size_error);
  if (size_error) return Refuse(res, 500, "study " + study.id() + ": its file is missing");
  StreamFile(res, file.path, size, "application/octet-stream", "study-" + study.id() + ".h5");
}

void CancelStudy(const StudyRoutesContext& c, const Request& req, Response& res) {
  const User* user = nullptr;
  Study study;
  if (!StudyOfUrl(c, req, res, &user, &study)) return;
  const Verdict v = VerdictOf(CancelVisibleStudy(c.studies, c.monitor, *user, study));
  if (!v.ok()) return Refuse(res, v.status, v.message);
  const Verdict now = c.access.VisibleStudy(*user, study.id(), &study);
  if (!now.ok()) return Refuse(res, now.status, now.message);
  Json(res, StudyJson(study));
}

}  // namespace

void AddStudyRoutes(httplib::Server& server, StudyRoutesContext& c) {
  server.Get("/api/studies", [&c](const Request& req, Response& res) { ListStudies(c, req, res); });
  server.Get("/api/studies/([^/]+)",
             [&c](const Request& req, Response& res) { GetStudy(c, req, res); });
  server.Get("/api/studies/([^/]+)/table",
             [&c](const Request& req, Response& res) { GetStudyTable(c, req, res); });
  server.Get("/api/studies/([^/]+)/study.h5",
             [&c](const Request& req, Response& res) { DownloadStudyFile(c, req, res); });
  server.Post("/api/studies/([^/]+)/cancel",
              [&c](const Request& req, Response& res) { CancelStudy(c, req, res); });
}

}  // namespace craterd::dashboard
