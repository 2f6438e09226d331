#include "server/dashboard/page_routes.hpp"

#include <functional>
#include <string>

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

// A page of one job or study: served to a user who may see the URL's id, otherwise the API's
// refusal (400/403/404) as text, so a bad link fails at once.
using Check = std::function<Verdict(const crater::server::User&, const std::string& id)>;
void ItemPage(const StaticPages& pages, Access& access, const std::string& name, const Check& check,
              const Request& req, Response& res) {
  const auto* user = access.Caller(req);
  if (!user) return Page(pages, access, "", req, res);
  const Verdict v = check(*user, req.matches[1]);
  if (!v.ok()) {
    res.status = v.status;
    res.set_content(v.message + "\n", "text/plain; charset=utf-8");
    return;
  }
  Serve(pages, name, res);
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
  server.Get("/studies", [&](const Request& req, Response& res) {
    Page(pages, access, "studies.html", req, res);
  });
  const Check job = [&access](const auto& user, const std::string& id) {
    crater::v1::Job found;
    LiveStatus live;
    return access.VisibleJob(user, id, &found, &live);
  };
  server.Get("/jobs/([^/]+)", [&pages, &access, job](const Request& req, Response& res) {
    ItemPage(pages, access, "job.html", job, req, res);
  });
  const Check study = [&access](const auto& user, const std::string& id) {
    crater::v1::Study found;
    return access.VisibleStudy(user, id, &found);
  };
  server.Get("/studies/([^/]+)", [&pages, &access, study](const Request& req, Response& res) {
    ItemPage(pages, access, "study.html", study, req, res);
  });
  // For load balancers and monitoring: public, no data, answered while the daemon serves.
  server.Get("/healthz", [](const Request&, Response& res) {
    res.set_content(std::string("{\"status\": \"ok\", \"version\": \"") + CRATER_VERSION + "\"}\n",
                    "application/json");
    res.set_header("Cache-Control", "no-store");
  });
  // Scripts and styles are public (they hold no data), so the login page can use them.
  server.Get("/static/([^/]+)", [&pages](const Request& req, Response& res) {
    Serve(pages, req.matches[1], res);
    res.set_header("Cache-Control", "no-cache");
  });
}

}  // namespace craterd::dashboard
