#include "server/dashboard/dashboard_server.hpp"

#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>

#include "server/dashboard/access.hpp"
#include "server/dashboard/api_routes.hpp"
#include "server/dashboard/elastic_pool.hpp"
#include "server/dashboard/event_stream.hpp"
#include "server/dashboard/http.hpp"
#include "server/dashboard/live_status.hpp"
#include "server/dashboard/metrics.hpp"
#include "server/dashboard/page_routes.hpp"
#include "server/dashboard/sessions.hpp"
#include "server/dashboard/static_pages.hpp"
#include "server/dashboard/study_routes.hpp"
#include "server/dashboard/views.hpp"

namespace craterd::dashboard {
namespace {

// Scripts, styles, images and connections only from this origin; no inline script or style, no
// framing, no plugins, forms post only here.
constexpr const char* kContentSecurityPolicy =
    "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self'; connect-src 'self'; "
    "form-action 'self'; frame-ancestors 'none'; base-uri 'none'";

EventStreamOptions StreamOptionsFor(const crater::server::Config& c) {
  EventStreamOptions o;
  o.max_streams = c.dashboard().max_event_streams();
  o.events_per_stream = c.dashboard().events_per_stream();
  o.heartbeat =
      std::chrono::milliseconds(static_cast<std::int64_t>(c.heartbeat_seconds() * 1000.0));
  return o;
}

std::unique_ptr<httplib::Server> NewServer(const crater::server::Config& c) {
  if (!c.has_tls()) return std::make_unique<httplib::Server>();
  auto server =
      std::make_unique<httplib::SSLServer>(c.tls().cert_file().c_str(), c.tls().key_file().c_str());
  if (!server->is_valid())
    throw std::runtime_error("dashboard: cannot load tls.cert_file / tls.key_file");
  return server;
}

// A POST from a page of another origin is refused even though the SameSite=Strict cookie would
// not be sent with it anyway (defence in depth for older browsers): its Origin, else its Referer,
// names another origin, or the browser's Sec-Fetch-Site says it came from another site or a
// sibling subdomain (issue 32: a Referer or Sec-Fetch-Site alone was let through).
bool CrossOrigin(const httplib::Request& req) {
  if (req.method != "POST") return false;
  const std::string host = req.get_header_value("Host");
  const auto ours = [&host](const std::string& url) {
    for (const std::string scheme : {"http://", "https://"}) {
      const std::string origin = scheme + host;
      if (url.compare(0, origin.size(), origin) == 0 &&
          (url.size() == origin.size() || url[origin.size()] == '/'))
        return true;
    }
    return false;
  };
  const std::string site = req.get_header_value("Sec-Fetch-Site");
  if (site == "cross-site" || site == "same-site") return true;
  if (req.has_header("Origin")) return !ours(req.get_header_value("Origin"));
  return req.has_header("Referer") && !ours(req.get_header_value("Referer"));
}

// At most this many header lines in a request (httplib 0.11 has no limit of its own).
constexpr std::size_t kMaxHeaders = 100;
// Request bodies: a login form or an empty POST; anything larger is refused unread.
constexpr std::size_t kMaxBodyBytes = 64 * 1024;
// Threads for connections beyond the event streams' (ElasticPool).
constexpr std::size_t kConnectionThreads = 256;

// cpp-httplib reads a body only for POST, PUT, PATCH and DELETE: the body of a GET, HEAD or
// OPTIONS would be read as the next request on the connection (request smuggling), so such a
// request is refused and the connection closed (found by the spec fuzzer, issue 32).
bool BodyWithoutContent(const httplib::Request& req) {
  if (req.method == "POST" || req.method == "PUT" || req.method == "PATCH" ||
      req.method == "DELETE") {
    return false;
  }
  const std::string length = req.get_header_value("Content-Length");
  return (!length.empty() && length != "0") || req.has_header("Transfer-Encoding");
}

std::string StatusText(int status) {
  switch (status) {
    case 400:
      return "bad request";
    case 404:
      return "not found";
    case 405:
      return "method not allowed";
    case 411:
      return "length required";
    case 413:
      return "request too large";
    case 431:
      return "request header fields too large";
    default:
      return "HTTP status " + std::to_string(status);
  }
}

std::pair<std::string, int> HostAndPort(const std::string& address) {
  const auto colon = address.rfind(':');
  if (colon == std::string::npos)
    throw std::runtime_error("dashboard.listen_address: expected host:port");
  return {address.substr(0, colon), std::stoi(address.substr(colon + 1))};
}

}  // namespace

struct DashboardServer::Parts {
  Parts(const crater::server::Config& c, JobStore& store, Scheduler& scheduler, EventRelay& relay,
        const JobLayout& layout, StudyStore& studies, StudyMonitor& monitor, const ServiceLog& log)
      : config(c),
        job_store(store),
        event_relay(relay),
        service_log(log),
        sessions(c, std::chrono::seconds(
                        static_cast<std::int64_t>(c.dashboard().session_hours() * 3600))),
        live(layout),
        access(sessions, store, live, studies),
        streams(relay, layout, StreamOptionsFor(c)),
        api{access,      store,        scheduler, streams, layout, c.bed_cache_dir(),
            c.has_tls(), failed_logins},
        study_api{access, studies, monitor} {}
  void Configure(httplib::Server& server);
  MetricGauges Gauges();

  const crater::server::Config& config;
  JobStore& job_store;
  EventRelay& event_relay;
  const ServiceLog& service_log;
  std::mutex metered_mutex;
  std::set<std::string> metered;  // the running jobs of the last scrape
  Sessions sessions;
  LiveStatusBoard live;
  Access access;
  EventStreams streams;
  SubmissionRate failed_logins;
  ApiContext api;
  StudyRoutesContext study_api;
  std::unique_ptr<StaticPages> pages;
  std::unique_ptr<httplib::Server> server;
  std::thread thread;
};

DashboardServer::DashboardServer(const crater::server::Config& config, JobStore& store,
                                 Scheduler& scheduler, EventRelay& relay, JobLayout layout,
                                 StudyStore& studies, StudyMonitor& monitor, const ServiceLog& log)
    : parts_(std::make_unique<Parts>(config, store, scheduler, relay, layout, studies, monitor,
                                     log)) {}

// The queue and the running jobs from the store; each running job's rate from its log's latest
// progress (grains × steps per second of its phase).
MetricGauges DashboardServer::Parts::Gauges() {
  MetricGauges g;
  g.queued = static_cast<std::int64_t>(job_store.WithState(crater::v1::QUEUED).size());
  const auto running = job_store.WithState(crater::v1::RUNNING);
  g.running = static_cast<std::int64_t>(running.size());
  std::set<std::string> now;
  for (const auto& job : running) {
    now.insert(job.id());
    const LiveStatus status = live.Update(job.id());
    if (status.progress) {
      g.particle_steps_per_second +=
          status.progress->steps_per_second() * static_cast<double>(job.grains());
    }
  }
  // The readers of jobs that ended since the last scrape are not needed any more.
  std::lock_guard lock(metered_mutex);
  for (const auto& id : metered) {
    if (!now.count(id)) live.Forget(id);
  }
  metered = std::move(now);
  g.events_relayed = event_relay.relayed();
  g.watchers = event_relay.watchers();
  return g;
}

DashboardServer::~DashboardServer() { Shutdown(); }

void DashboardServer::Parts::Configure(httplib::Server& s) {
  s.set_default_headers({{"Content-Security-Policy", kContentSecurityPolicy},
                         {"X-Content-Type-Options", "nosniff"},
                         {"X-Frame-Options", "DENY"},
                         {"Referrer-Policy", "same-origin"}});
  // Each open event stream holds a thread; each other connection one while it is served.
  const auto threads =
      static_cast<std::size_t>(config.dashboard().max_event_streams()) + kConnectionThreads;
  s.new_task_queue = [threads] { return new ElasticPool(threads); };
  s.set_payload_max_length(kMaxBodyBytes);
  // One request per connection. A request refused before httplib read its body (a cross-origin
  // POST, a GET or HEAD with a body) leaves that body in the connection, where it was read as
  // the start of the next request (found by py_spec_fuzz, issue 32); httplib cannot be told
  // to close one connection, so none is kept alive. Event streams are one request each anyway.
  s.set_keep_alive_max_count(1);
  s.set_pre_routing_handler([](const httplib::Request& req, httplib::Response& res) {
    if (req.headers.size() > kMaxHeaders) {
      res.status = 431;
      res.set_header("Connection", "close");
      res.set_content(ErrorJson("more than " + std::to_string(kMaxHeaders) + " header lines"),
                      "application/json");
      return httplib::Server::HandlerResponse::Handled;
    }
    // httplib 0.11 reads a chunked body whole whatever its payload limit: only bodies of a
    // stated length are taken (browsers send one with every form and fetch).
    if (req.has_header("Transfer-Encoding") && !BodyWithoutContent(req)) {
      res.status = 411;
      res.set_header("Connection", "close");
      res.set_content(ErrorJson("Transfer-Encoding refused: send Content-Length"),
                      "application/json");
      return httplib::Server::HandlerResponse::Handled;
    }
    if (BodyWithoutContent(req)) {
      res.status = 400;
      res.set_header("Connection", "close");
      res.set_content(ErrorJson(req.method + " with a body refused"), "application/json");
      return httplib::Server::HandlerResponse::Handled;
    }
    if (!CrossOrigin(req)) return httplib::Server::HandlerResponse::Unhandled;
    res.status = 403;
    res.set_content(ErrorJson("cross-origin POST refused"), "application/json");
    return httplib::Server::HandlerResponse::Handled;
  });
  s.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    // A request line httplib could not read (400, 414) leaves the method unknown: it may have
    // been HEAD, whose answer has no body, so none is sent and the connection is closed.
    if (req.method.empty()) {
      res.set_header("Connection", "close");
      return;
    }
    if (res.body.empty()) res.set_content(ErrorJson(StatusText(res.status)), "application/json");
  });
  // A handler's exception fails its request, never the daemon.
  s.set_exception_handler(
      [](const httplib::Request&, httplib::Response& res, std::exception_ptr error) {
        std::string message = "internal error";
        try {
          if (error) std::rethrow_exception(error);
        } catch (const std::exception& e) {
          message = e.what();
        }
        res.status = 500;
        res.set_content(ErrorJson(message), "application/json");
      });
  AddApiRoutes(s, api);
  AddStudyRoutes(s, study_api);
  AddPageRoutes(s, *pages, access);
  // For Prometheus: public as /healthz, counts only.
  s.Get("/metrics", [this](const httplib::Request&, httplib::Response& res) {
    res.set_content(MetricsText(service_log, Gauges()), "text/plain; version=0.0.4; charset=utf-8");
    res.set_header("Cache-Control", "no-store");
  });
}

int DashboardServer::Start() {
  Parts& p = *parts_;
  const auto& d = p.config.dashboard();
  p.pages = std::make_unique<StaticPages>(d.static_dir(), d.chart_js());
  p.server = NewServer(p.config);
  p.Configure(*p.server);
  const auto [host, port] = HostAndPort(d.listen_address());
  const int bound = port == 0 ? p.server->bind_to_any_port(host)
                              : (p.server->bind_to_port(host, port) ? port : -1);
  if (bound <= 0) throw std::runtime_error("dashboard: cannot listen on " + d.listen_address());
  p.thread = std::thread([&p] { p.server->listen_after_bind(); });
  return bound;
}

void DashboardServer::Shutdown() {
  parts_->streams.Shutdown();
  if (parts_->server) parts_->server->stop();
  if (parts_->thread.joinable()) parts_->thread.join();
}

}  // namespace craterd::dashboard
