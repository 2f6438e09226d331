#include "server/dashboard/api_routes.hpp"

#include <filesystem>
#include <regex>

#include "server/common/job_state.hpp"
#include "server/dashboard/responses.hpp"
#include "server/dashboard/views.hpp"
#include "server/jobs/bed_catalog.hpp"
#include "server/jobs/result_integrity.hpp"

namespace craterd::dashboard {
namespace {

namespace fs = std::filesystem;
using crater::server::User;
using httplib::Request;
using httplib::Response;

// Failed logins a minute from one address before every login from it is refused unchecked (so
// that a refusal says nothing of the token tried) until the minute has room again (issue 32).
constexpr int kFailedLoginsPerMinute = 10;

void Login(const ApiContext& c, const Request& req, Response& res) {
  if (!c.failed_logins.HasRoom(req.remote_addr, kFailedLoginsPerMinute)) {
    Refuse(res, 429,
           "login: more than " + std::to_string(kFailedLoginsPerMinute) +
               " failed logins in a minute from " + req.remote_addr + "; retry in a minute");
    res.set_header("Retry-After", "60");
    return;
  }
  const auto session = c.access.sessions().Login(req.get_param_value("token"));
  if (!session) {
    c.failed_logins.Allow(req.remote_addr, kFailedLoginsPerMinute);
    res.status = 303;
    res.set_header("Location", "/login?failed=1");
    return;
  }
  // The session this browser held ends: a login never continues a session it did not make.
  c.access.sessions().Logout(CookieValue(req, kSessionCookie));
  const auto age = std::to_string(c.access.sessions().lifetime().count());
  res.set_header("Set-Cookie", std::string(kSessionCookie) + "=" + *session +
                                   "; Path=/; Max-Age=" + age + "; HttpOnly; SameSite=Strict" +
                                   (c.secure_cookie ? "; Secure" : ""));
  res.status = 303;
  res.set_header("Location", "/");
}

void Logout(const ApiContext& c, const Request& req, Response& res) {
  c.access.sessions().Logout(CookieValue(req, kSessionCookie));
  res.set_header("Set-Cookie", std::string(kSessionCookie) +
                                   "=; Path=/; Max-Age=0; HttpOnly; SameSite=Strict" +
                                   (c.secure_cookie ? "; Secure" : ""));
  res.status = 303;
  res.set_header("Location", "/login");
}

void ListJobs(const ApiContext& c, const Request& req, Response& res) {
  const User* user = Authenticated(c.access, req, res);
  if (!user) return;
  ListQuery query;
  query.owner = user->admin() ? "" : user->name();
  query.page_size = 200;
  std::vector<std::pair<crater::v1::Job, LiveStatus>> rows;
  for (auto& job : c.store.List(query).jobs) {
    LiveStatus live = c.access.Refresh(job);
    rows.emplace_back(std::move(job), std::move(live));
  }
  Json(res, JobListJson(rows, *user));
}

// The job of the URL for its caller, or false after answering 400/401/403/404.
bool JobOfUrl(const ApiContext& c, const Request& req, Response& res, const User** user,
              crater::v1::Job* job, LiveStatus* live) {
  *user = Authenticated(c.access, req, res);
  if (!*user) return false;
  const Verdict v = c.access.VisibleJob(**user, req.matches[1], job, live);
  if (!v.ok()) Refuse(res, v.status, v.message);
  return v.ok();
}

void GetJob(const ApiContext& c, const Request& req, Response& res) {
  const User* user = nullptr;
  crater::v1::Job job;
  LiveStatus live;
  if (JobOfUrl(c, req, res, &user, &job, &live)) Json(res, JobJson(job, live, true));
}

// Last-Event-ID (an EventSource reconnecting) wins over ?after= (the page's first connect).
bool AfterSeq(const Request& req, std::uint64_t* after) {
  static const std::regex kDigits("[0-9]{1,19}");
  std::string text = req.get_header_value("Last-Event-ID");
  if (text.empty()) text = req.has_param("after") ? req.get_param_value("after") : "0";
  if (!std::regex_match(text, kDigits)) return false;
  *after = std::stoull(text);
  return true;
}

void WatchJob(const ApiContext& c, const Request& req, Response& res) {
  const User* user = nullptr;
  crater::v1::Job job;
  LiveStatus live;
  if (!JobOfUrl(c, req, res, &user, &job, &live)) return;
  std::uint64_t after = 0;
  if (!AfterSeq(req, &after))
    return Refuse(res, 400, "Last-Event-ID / after: expected a sequence number");
  Access& access = c.access;
  const std::string id = job.id();
  c.streams.Serve(
      job, after, [&access, id] { return access.EndedInStore(id); }, res);
}

// The result files a SUCCEEDED impact wrote, by the only names a URL may give.
fs::path ResultPath(const ApiContext& c, const std::string& id, const std::string& name) {
  if (name == "result.h5") return c.layout.result_h5(id);
  if (name == "result.xmf") return c.layout.result_xmf(id);
  if (name == "summary.json") return c.layout.summary(id);
  if (name == "crater.json") return c.layout.dir(id) / "crater.json";
  return {};
}

void ServeResultFile(const ApiContext& c, const Request& req, Response& res) {
  const User* user = nullptr;
  crater::v1::Job job;
  LiveStatus live;
  if (!JobOfUrl(c, req, res, &user, &job, &live)) return;
  const std::string name = req.matches[2];
  const fs::path path = ResultPath(c, job.id(), name);
  if (path.empty())
    return Refuse(res, 404,
                  "no result file " + name + " (result.h5, result.xmf, summary.json, crater.json)");
  if (job.kind() != crater::v1::IMPACT || job.state() != crater::v1::SUCCEEDED) {
    return Refuse(
        res, 409,
        "job " + job.id() + " is " + crater::v1::JobState_Name(job.state()) + ": no result yet");
  }
  std::error_code error;
  const auto size = fs::file_size(path, error);
  if (error) return Refuse(res, 404, name + " of job " + job.id() + " is missing");
  if (name == "result.h5") {
    // Checked against the checksum stored when the job ended, before anything is sent.
    const auto stored = c.store.Get(job.id());
    if (stored) job.set_result_sha256(stored->result_sha256());
    const std::string damage =
        ResultDamage(job, ResultChecksum(path), stored && Ended(stored->state()));
    if (!damage.empty()) return Refuse(res, 500, damage);
  }
  const bool json = name.size() > 5 && name.compare(name.size() - 5, 5, ".json") == 0;
  StreamFile(res, path, size, json ? "application/json" : "application/octet-stream",
             json ? "" : job.id() + "-" + name);
}

void CancelJob(const ApiContext& c, const Request& req, Response& res) {
  const User* user = nullptr;
  crater::v1::Job job;
  LiveStatus live;
  if (!JobOfUrl(c, req, res, &user, &job, &live)) return;
  switch (c.scheduler.Cancel(job.id(), user->name())) {
    case CancelOutcome::kAlreadyEnded:
      return Refuse(res, 409, "job " + job.id() + " has already ended");
    case CancelOutcome::kNotFound:
      return Refuse(res, 404, "no job " + job.id());
    case CancelOutcome::kCancelled:
    case CancelOutcome::kStopping:
      break;
  }
  if (auto current = c.store.Get(job.id())) job = std::move(*current);
  Json(res, JobJson(job, c.access.Refresh(job), false));
}

}  // namespace

void AddApiRoutes(httplib::Server& server, ApiContext& c) {
  server.Post("/api/login", [&c](const Request& req, Response& res) { Login(c, req, res); });
  server.Post("/api/logout", [&c](const Request& req, Response& res) { Logout(c, req, res); });
  server.Get("/api/me", [&c](const Request& req, Response& res) {
    if (const User* user = Authenticated(c.access, req, res)) Json(res, JobListJson({}, *user));
  });
  server.Get("/api/jobs", [&c](const Request& req, Response& res) { ListJobs(c, req, res); });
  server.Get("/api/jobs/([^/]+)", [&c](const Request& req, Response& res) { GetJob(c, req, res); });
  server.Get("/api/jobs/([^/]+)/events",
             [&c](const Request& req, Response& res) { WatchJob(c, req, res); });
  server.Get("/api/jobs/([^/]+)/files/([^/]+)",
             [&c](const Request& req, Response& res) { ServeResultFile(c, req, res); });
  server.Post("/api/jobs/([^/]+)/cancel",
              [&c](const Request& req, Response& res) { CancelJob(c, req, res); });
  server.Get("/api/beds", [&c](const Request& req, Response& res) {
    if (Authenticated(c.access, req, res)) Json(res, BedsJson(ListPreparedBeds(c.bed_cache)));
  });
}

}  // namespace craterd::dashboard
