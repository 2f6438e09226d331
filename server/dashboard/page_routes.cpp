#include "server/dashboard/page_routes.hpp"

#include "server/dashboard/views.hpp"

namespace craterd::dashboard {
namespace {

using httplib::Request;
using httplib::Response;

void Serve(const StaticPages& pages, const std::string& name, Response& res) {
  const StaticFile* file = pages.Find(name);
  if (!file) {
    res.status = 404;
    res.set_content(ErrorJson("no such file: " + name), "application/json");
    return;
  }
  res.set_content(file->body, file->content_type);
}

// Serves the page to a logged-in user; sends anyone else to the login form.
void Page(const StaticPages& pages, Access& access, const std::string& name, const Request& req,
          Response& res) {
  if (!access.Caller(req)) {
    res.status = 303;
    res.set_header("Location", "/login");
    return;
  }
  Serve(pages, name, res);
}

void JobPage(const StaticPages& pages, Access& access, const Request& req, Response& res) {
  const auto* user = access.Caller(req);
  if (!user) return Page(pages, access, "", req, res);
  crater::v1::Job job;
  LiveStatus live;
  const Verdict v = access.VisibleJob(*user, req.matches[1], &job, &live);
  if (!v.ok()) {
    res.status = v.status;
    res.set_content(v.message + "\n", "text/plain; charset=utf-8");
    return;
  }
  Serve(pages, "job.html", res);
}

}  // namespace

void AddPageRoutes(httplib::Server& server, const StaticPages& pages, Access& access) {
  server.Get("/login",
             [&pages](const Request&, Response& res) { Serve(pages, "login.html", res); });
  server.Get(
      "/", [&](const Request& req, Response& res) { Page(pages, access, "index.html", req, res); });
  server.Get("/beds", [&](const Request& req, Response& res) {
    Page(pages, access, "beds.html", req, res);
  });
  server.Get("/jobs/([^/]+)",
             [&](const Request& req, Response& res) { JobPage(pages, access, req, res); });
  // Scripts and styles are public (they hold no data), so the login page can use them.
  server.Get("/static/([^/]+)", [&pages](const Request& req, Response& res) {
    Serve(pages, req.matches[1], res);
    res.set_header("Cache-Control", "no-cache");
  });
}

}  // namespace craterd::dashboard
