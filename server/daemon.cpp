#include "server/daemon.hpp"

#include <fcntl.h>
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>
#include <grpcpp/security/server_credentials.h>
#include <grpcpp/server_builder.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "server/api/call_log_interceptor.hpp"
#include "server/api/parse_failure_interceptor.hpp"
#include "server/launch/local_launcher.hpp"
#include "server/launch/slurm_launcher.hpp"

namespace craterd {
namespace {

namespace fs = std::filesystem;

// A directory craterd must write in: created when missing, and probed with a file of its own,
// so that an unwritable one is refused at start rather than failing every job.
void RequireWritableDir(const fs::path& dir, const std::string& field) {
  std::error_code error;
  fs::create_directories(dir, error);
  const fs::path probe = dir / (".craterd-write-test-" + std::to_string(::getpid()));
  const int fd = error ? -1 : ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) {
    const std::string why = error ? error.message() : std::strerror(errno);
    throw std::runtime_error(field + ": " + dir.string() +
                             " is not a directory craterd can write in (" + why + ")");
  }
  ::close(fd);
  fs::remove(probe, error);
}

// Creates the data directory before the store opens its file inside it.
const crater::server::Config& WithDataDir(const crater::server::Config& config) {
  RequireWritableDir(config.data_dir(), "data_dir");
  RequireWritableDir(fs::path(config.data_dir()) / "jobs", "data_dir");
  RequireWritableDir(config.bed_cache_dir(), "bed_cache_dir");
  return config;
}

std::unique_ptr<Launcher> LocalLauncherFor(const crater::server::Config& c) {
  LocalLauncherOptions o;
  o.solver_path = c.solver_path();
  o.mpirun_path = c.mpirun_path();
  o.ranks = c.ranks_per_job();
  o.environment.insert(c.solver_environment().begin(), c.solver_environment().end());
  return std::make_unique<LocalLauncher>(std::move(o));
}

std::unique_ptr<Launcher> SlurmLauncherFor(const crater::server::Config& c) {
  const auto& s = c.slurm();
  SlurmLauncherOptions o;
  o.solver_path = c.solver_path();
  o.ranks = c.ranks_per_job();
  o.partition = s.partition();
  o.account = s.account();
  o.sbatch_options.assign(s.sbatch_options().begin(), s.sbatch_options().end());
  o.srun_options.assign(s.srun_options().begin(), s.srun_options().end());
  o.time_limit = TimeLimitPolicy{s.time_limit_minutes(), s.max_time_limit_minutes(),
                                 s.particle_steps_per_second()};
  o.environment.insert(c.solver_environment().begin(), c.solver_environment().end());
  o.bin_dir = s.bin_dir();
  o.poll_interval = std::chrono::milliseconds(static_cast<std::int64_t>(s.poll_seconds() * 1000.0));
  o.max_resumes = c.max_resumes();
  o.warning_seconds = s.warning_seconds();
  return std::make_unique<SlurmLauncher>(std::move(o));
}

std::unique_ptr<Launcher> LauncherFor(const crater::server::Config& c) {
  return c.launcher() == "slurm" ? SlurmLauncherFor(c) : LocalLauncherFor(c);
}

SchedulerOptions SchedulerOptionsFor(const crater::server::Config& c, DiskSpace* disk) {
  SchedulerOptions o;
  o.disk = disk;
  o.max_concurrent_jobs = c.max_concurrent_jobs();
  o.max_resumes = c.max_resumes();
  o.cancel_grace =
      std::chrono::milliseconds(static_cast<std::int64_t>(c.cancel_grace_seconds() * 1000.0));
  o.bed_cache = c.bed_cache_dir();
  return o;
}

std::string ReadFile(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw std::runtime_error("cannot read " + path);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

std::shared_ptr<grpc::ServerCredentials> Credentials(const crater::server::Config& c) {
  if (!c.has_tls()) return grpc::InsecureServerCredentials();
  grpc::SslServerCredentialsOptions options;
  options.pem_key_cert_pairs.push_back(
      {ReadFile(c.tls().key_file()), ReadFile(c.tls().cert_file())});
  return grpc::SslServerCredentials(options);
}

}  // namespace

Daemon::Daemon(crater::server::Config config)
    : config_(std::move(config)),
      layout_(WithDataDir(config_).data_dir()),
      disk_(config_.data_dir(), static_cast<std::uint64_t>(config_.min_free_disk_mb()) << 20,
            static_cast<std::uint64_t>(config_.disk_reserve_mb()) << 20),
      store_(layout_.store()),
      launcher_(LauncherFor(config_)),
      scheduler_(SchedulerOptionsFor(config_, &disk_), store_, *launcher_, relay_, layout_),
      service_(config_, store_, scheduler_, relay_, layout_, watch_pool_),
      study_store_(layout_.study_store()),
      study_monitor_(study_store_, store_, scheduler_, layout_,
                     fs::path(config_.solver_path()).parent_path() / "crater-study-pack"),
      study_service_(config_, study_store_, study_monitor_, watch_pool_) {
  log_.Open(config_.log_file());
  store_.SetLog(&log_);
  study_store_.SetLog(&log_);
}

Daemon::~Daemon() { Shutdown(); }

void Daemon::Start() {
  disk_.Replenish();
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  builder.AddListeningPort(config_.listen_address(), Credentials(config_), &port_);
  builder.RegisterService(&service_);
  builder.RegisterService(&study_service_);
  // Interceptors see an answer's status in their order: the call log after the parse-failure
  // rewording, so it logs what the client gets.
  auto interceptors = ParseFailureInterceptors();
  interceptors.push_back(CallLogInterceptor(log_));
  builder.experimental().SetInterceptorCreators(std::move(interceptors));
  server_ = builder.BuildAndStart();
  if (!server_ || port_ == 0)
    throw std::runtime_error("cannot listen on " + config_.listen_address());
  if (!config_.dashboard().listen_address().empty()) {
    dashboard_ = std::make_unique<dashboard::DashboardServer>(
        config_, store_, scheduler_, relay_, layout_, study_store_, study_monitor_, log_);
    dashboard_port_ = dashboard_->Start();
  }
  scheduler_.Start();
  study_monitor_.Start();
}

void Daemon::Shutdown(std::chrono::milliseconds grace) {
  relay_.Shutdown();  // first, so that open watch streams return instead of holding shutdown up
  study_service_.Shutdown();
  if (dashboard_) dashboard_->Shutdown();
  if (server_) {
    // Returns once every call is done, the watch streams' OnDone included: their last steps run
    // on watch_pool_, which is still running.
    server_->Shutdown(std::chrono::system_clock::now() + grace);
    server_.reset();
  }
  watch_pool_.Stop();
  study_monitor_.Stop();  // before the scheduler it cancels and wakes
  scheduler_.Stop();
}

}  // namespace craterd
