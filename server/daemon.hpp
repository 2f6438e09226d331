// craterd assembled: job store, launcher (local or Slurm), event relay, scheduler, study store and
// monitor, and the gRPC server (impact and study services, with the health and reflection
// services). craterd_main.cpp and the service tests both run this.
#pragma once

#include <grpcpp/server.h>

#include <filesystem>
#include <memory>

#include "server/api/impact_service.hpp"
#include "server/api/study_service.hpp"
#include "server/common/disk_space.hpp"
#include "server/common/service_log.hpp"
#include "server/common/task_pool.hpp"
#include "server/config/craterd_config.pb.h"
#include "server/dashboard/dashboard_server.hpp"
#include "server/jobs/event_relay.hpp"
#include "server/jobs/scheduler.hpp"
#include "server/launch/launcher.hpp"
#include "server/store/job_store.hpp"
#include "server/store/study_store.hpp"
#include "server/studies/study_monitor.hpp"

namespace craterd {

class Daemon {
 public:
  explicit Daemon(crater::server::Config config);
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  // Binds the listen address and starts serving; throws std::runtime_error when it cannot.
  void Start();
  // The bound port (the one chosen when the config said port 0).
  int port() const { return port_; }
  // The web dashboard's bound port; 0 when dashboard.listen_address is unset.
  int dashboard_port() const { return dashboard_port_; }
  // Stops accepting calls, ends open watch streams (UNAVAILABLE: clients resume with
  // after_seq), finishes calls in flight for up to `grace` (then cancels them), and stops
  // scheduling. Running solvers keep running; the next daemon re-attaches to them.
  void Shutdown(std::chrono::milliseconds grace = std::chrono::milliseconds(5000));

 private:
  crater::server::Config config_;
  ServiceLog log_;  // the structured log and counters (first: the others write to it)
  JobLayout layout_;
  DiskSpace disk_;  // data_dir's (issue 32)
  JobStore store_;
  std::unique_ptr<Launcher> launcher_;  // local or Slurm, as the config says
  EventRelay relay_;
  // Every open WatchJob and WatchStudy stream takes its steps here, and no stream holds a thread
  // while it waits. Two threads: steps are short (a chunk of a log, a row of a store) and the
  // machines craterd runs on have few cores to spare beside the solvers. Shutdown stops it
  // after the gRPC server, when every stream has ended.
  TaskPool watch_pool_{2};
  Scheduler scheduler_;
  ImpactServiceImpl service_;
  StudyStore study_store_;
  StudyMonitor study_monitor_;
  StudyServiceImpl study_service_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
  std::unique_ptr<dashboard::DashboardServer> dashboard_;  // when configured
  int dashboard_port_ = 0;
};

}  // namespace craterd
