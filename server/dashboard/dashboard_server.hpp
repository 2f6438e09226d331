// The web dashboard: an HTTP (or, with the config's tls, HTTPS) server on its own listen
// address beside the gRPC one, on cpp-httplib (Debian's libcpp-httplib). It reads the same
// job store, event logs, bed cache and study store as the gRPC services and changes state only
// through the scheduler and the study monitor (cancel), so the two front ends cannot disagree.
#pragma once

#include <memory>

#include "server/common/service_log.hpp"
#include "server/config/craterd_config.pb.h"
#include "server/jobs/event_relay.hpp"
#include "server/jobs/job_layout.hpp"
#include "server/jobs/scheduler.hpp"
#include "server/store/job_store.hpp"
#include "server/store/study_store.hpp"
#include "server/studies/study_monitor.hpp"

namespace craterd::dashboard {

// httplib.h stays out of this header: it pulls in <resolv.h>, whose _res macro breaks Eigen in
// the daemon's other headers.
class DashboardServer {
 public:
  // `log`: the counters GET /metrics serves (docs/operations.md, "Metrics").
  DashboardServer(const crater::server::Config& config, JobStore& store, Scheduler& scheduler,
                  EventRelay& relay, JobLayout layout, StudyStore& studies, StudyMonitor& monitor,
                  const ServiceLog& log);
  ~DashboardServer();
  DashboardServer(const DashboardServer&) = delete;
  DashboardServer& operator=(const DashboardServer&) = delete;

  // Loads the pages, binds dashboard.listen_address and serves on a thread of its own; returns
  // the bound port. Throws std::runtime_error when it cannot.
  int Start();
  // Ends open event streams and stops serving.
  void Shutdown();

 private:
  struct Parts;
  std::unique_ptr<Parts> parts_;
};

}  // namespace craterd::dashboard
