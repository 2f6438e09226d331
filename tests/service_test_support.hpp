// Shared fixture of the craterd service tests: a temporary data directory (real SQLite), a
// Daemon on 127.0.0.1:0 with real crater-solve runs, and clients that use only the public
// gRPC API. Included by every tests/test_service_*.cpp. LauncherTest runs one test body with
// each launcher (WithLauncher): "local", and "slurm" against the cluster SLURM_CONF names
// (deploy/slurm/start_cluster.sh); without one those skip, unless CRATER_REQUIRE_SLURM=1 (CI)
// makes them fail.
#pragma once

#include <google/protobuf/util/json_util.h>
#include <grpcpp/create_channel.h>
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/security/credentials.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <sstream>
#include <thread>

#include "crater/files/sha256.hpp"
#include "crater/run_plan.hpp"
#include "crater/spec/bed_cache.hpp"
#include "crater/spec/event_log.hpp"
#include "crater/spec/spec_adapter.hpp"
#include "crater/v1/scene.pb.h"
#include "crater/v1/service.grpc.pb.h"
#include "server/config/config.hpp"
#include "server/daemon.hpp"
#include "server/launch/slurm_commands.hpp"
#include "server/store/job_store.hpp"

namespace service_test {

namespace fs = std::filesystem;
using crater::v1::ImpactService;
using crater::v1::Job;
using crater::v1::JobEvent;
using grpc::StatusCode;

constexpr const char* kAlice = "alice-token-0123456789";
constexpr const char* kBob = "bob-token-0123456789ab";
constexpr const char* kAdmin = "admin-token-0123456789";

inline std::string ReadText(const fs::path& path) {
  std::ifstream file(path, std::ios::binary);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

// tiny.json with a shorter impact (stop.max_time), so a full run takes ~15 s here; edit()
// changes more.
inline std::string TinySpec(const std::function<void(crater::v1::SceneSpec&)>& edit = {}) {
  crater::v1::SceneSpec spec;
  const auto parsed = google::protobuf::util::JsonStringToMessage(
      ReadText(fs::path(CRATER_SOURCE_DIR) / "deploy/scenes/tiny.json"), &spec);
  EXPECT_TRUE(parsed.ok()) << parsed.ToString();
  spec.mutable_stop()->set_max_time(0.03);
  if (edit) edit(spec);
  std::string json;
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  EXPECT_TRUE(google::protobuf::util::MessageToJsonString(spec, &json, options).ok());
  return json;
}

// A spec that passes admission but whose solver fails: its bed is "in the cache" as a file that
// is not HDF5, without a description (a bed with one whose checksum no longer matches would be
// prepared again instead: test_service_integrity). tiny's bed: a bed tiny prepared before is
// replaced. (A too-long time step, the failure the tests used before, is refused at submit since
// issue 12.)
inline std::string FailingSpec(const fs::path& data_dir) {
  const std::string spec = TinySpec([](auto& s) { s.set_name("unreadable bed"); });
  fs::create_directories(data_dir / "beds");
  const crater::SceneConfig scene = crater::resolve(crater::scene_from_json(spec)).scene;
  const std::string hash = crater::bed_spec_hash(scene);
  std::error_code ignored;
  fs::remove(crater::cached_bed_info_file(data_dir / "beds", hash), ignored);
  std::ofstream(crater::cached_bed_file(data_dir / "beds", hash)) << "not HDF5";
  return spec;
}

// Processes whose command line names the job's directory (the solver and, with mpirun, its ranks).
inline int SolverProcesses(const fs::path& job_dir) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmdline = ReadText(entry.path() / "cmdline");
    for (char& c : cmdline) c = c == '\0' ? ' ' : c;
    std::ifstream stat(entry.path() / "stat");
    std::string pid, comm, state;
    stat >> pid >> comm >> state;
    if (state != "Z" && cmdline.find(job_dir.string()) != std::string::npos) ++count;
  }
  return count;
}

// SIGKILL to every process whose command line names `dir` (a test's solvers and their ranks,
// never a craterd, whose command line names only its config), until none is left (5 s at most).
inline void KillSolversUnder(const fs::path& dir) {
  for (int i = 0; i < 50 && SolverProcesses(dir) > 0; ++i) {
    for (const auto& entry : fs::directory_iterator("/proc")) {
      const std::string name = entry.path().filename().string();
      if (name.find_first_not_of("0123456789") != std::string::npos) continue;
      if (ReadText(entry.path() / "cmdline").find(dir.string()) != std::string::npos) {
        ::kill(static_cast<pid_t>(std::stol(name)), SIGKILL);
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

struct WatchResult {
  grpc::Status status;
  std::vector<JobEvent> events;
  int heartbeats = 0;
};

class ServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/craterd-test-XXXXXX";
    ASSERT_NE(mkdtemp(pattern), nullptr);
    data_dir_ = pattern;
  }

  void TearDown() override {
    daemon_.reset();
    std::error_code ignored;
    fs::remove_all(data_dir_, ignored);
  }

  // The daemon's config: loopback port 0, this test's data directory, the built crater-solve,
  // this test's launcher (slurm_config: the fields of its slurm block).
  std::string ConfigText(int ranks = 1, int concurrent = 1) const {
    std::ostringstream text;
    if (launcher_ == "slurm") text << "launcher: \"slurm\"\nslurm { " << slurm_config_ << " }\n";
    text << "listen_address: \"127.0.0.1:0\"\n"
         << "data_dir: \"" << data_dir_.string() << "\"\n"
         << "solver_path: \"" << CRATER_BINARY_DIR << "/solver/crater-solve\"\n"
         << "ranks_per_job: " << ranks << "\nmax_concurrent_jobs: " << concurrent << "\n"
         << "heartbeat_seconds: 1\ncancel_grace_seconds: 3\n"
         << "solver_environment { key: \"OMPI_ALLOW_RUN_AS_ROOT\" value: \"1\" }\n"
         << "solver_environment { key: \"OMPI_ALLOW_RUN_AS_ROOT_CONFIRM\" value: \"1\" }\n"
         << "solver_environment { key: \"OMPI_MCA_rmaps_base_oversubscribe\" value: \"1\" }\n"
         << "users { name: \"alice\" token: \"" << kAlice << "\" }\n"
         << "users { name: \"bob\" token: \"" << kBob << "\" max_grains_per_job: 100000 }\n"
         << "users { name: \"admin\" token: \"" << kAdmin << "\" admin: true }\n"
         << config_extra_;
    return text.str();
  }

  void StartDaemon(int ranks = 1, int concurrent = 1) {
    daemon_ = std::make_unique<craterd::Daemon>(craterd::ParseConfig(
        ConfigText(ranks, concurrent), data_dir_, fs::path(CRATER_BINARY_DIR) / "server"));
    daemon_->Start();
    Connect(daemon_->port());
  }

  // Points the client at a daemon on this port (in this process or another one).
  void Connect(int port) {
    channel_ = grpc::CreateChannel("127.0.0.1:" + std::to_string(port),
                                   grpc::InsecureChannelCredentials());
    stub_ = ImpactService::NewStub(channel_);
  }

  void StopDaemon() { daemon_.reset(); }

  static std::unique_ptr<grpc::ClientContext> As(const char* token) {
    auto context = std::make_unique<grpc::ClientContext>();
    if (token) context->AddMetadata("authorization", std::string("Bearer ") + token);
    // A guard against a hung call, not a timing check: a watch follows a whole tiny job (bed and
    // impact), which took over 3 minutes on a loaded 2-core machine; CTest's 900 s is the limit.
    context->set_deadline(std::chrono::system_clock::now() + std::chrono::minutes(10));
    return context;
  }

  grpc::Status Submit(const char* token, const std::string& spec, Job* job,
                      const std::string& request_id = "") {
    crater::v1::SubmitImpactRequest request;
    request.set_spec_json(spec);
    request.set_request_id(request_id);
    return stub_->SubmitImpact(As(token).get(), request, job);
  }

  grpc::Status GetJob(const char* token, const std::string& id, Job* job) {
    crater::v1::GetJobRequest request;
    request.set_job_id(id);
    return stub_->GetJob(As(token).get(), request, job);
  }

  grpc::Status Cancel(const char* token, const std::string& id, Job* job) {
    crater::v1::CancelJobRequest request;
    request.set_job_id(id);
    return stub_->CancelJob(As(token).get(), request, job);
  }

  // Watches until the stream ends, or until stop(event) is true (then the call is cancelled).
  WatchResult Watch(const char* token, const std::string& id, std::uint64_t after_seq,
                    const std::function<bool(const JobEvent&)>& stop = {}) {
    auto context = As(token);
    crater::v1::WatchJobRequest request;
    request.set_job_id(id);
    request.set_after_seq(after_seq);
    auto reader = stub_->WatchJob(context.get(), request);
    WatchResult result;
    crater::v1::WatchJobResponse response;
    while (reader->Read(&response)) {
      if (response.has_heartbeat()) {
        ++result.heartbeats;
        continue;
      }
      result.events.push_back(response.event());
      if (stop && stop(response.event())) {
        context->TryCancel();
        break;
      }
    }
    result.status = reader->Finish();
    return result;
  }

  // The health service's answer for the whole server ("" service): SERVING is field 1 = 1.
  bool Serving() {
    grpc::GenericStub generic(channel_);
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    grpc::Slice empty("", 0);
    grpc::ByteBuffer request(&empty, 1);  // an empty HealthCheckRequest
    grpc::ByteBuffer response;
    std::promise<grpc::Status> done;
    generic.UnaryCall(&context, "/grpc.health.v1.Health/Check", grpc::StubOptions(), &request,
                      &response, [&](grpc::Status s) { done.set_value(s); });
    if (!done.get_future().get().ok()) return false;
    std::vector<grpc::Slice> slices;
    response.Dump(&slices);
    std::string bytes;
    for (const auto& s : slices) bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
    return bytes == std::string("\x08\x01", 2);
  }

  fs::path JobDir(const std::string& id) const { return data_dir_ / "jobs" / id; }

  // Waits until the job store has the job in this state: the scheduler saw its solver end,
  // which may be a moment after the solver's own terminal event (which GetJob and ListJobs
  // already show). Reads the daemon's SQLite file through a second connection.
  bool WaitUntilStored(const std::string& id, crater::v1::JobState state,
                       std::chrono::seconds timeout = std::chrono::seconds(30)) {
    const auto give_up = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < give_up) {
      const auto stored = craterd::JobStore(data_dir_ / "jobs.sqlite").Get(id);
      if (stored && stored->state() == state) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  }

  std::string launcher_ = "local";
  std::string slurm_config_ = "time_limit_minutes: 10";
  std::string config_extra_;  // more top-level fields of the daemon's config
  fs::path data_dir_;
  std::unique_ptr<craterd::Daemon> daemon_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<ImpactService::Stub> stub_;
};

inline void ExpectContiguous(const std::vector<JobEvent>& events, std::uint64_t first) {
  for (std::size_t i = 0; i < events.size(); ++i) {
    ASSERT_EQ(events[i].seq(), first + i) << "gap or duplicate at event " << i;
  }
}

inline crater::v1::JobState FinalState(const WatchResult& w) {
  if (w.events.empty() || !w.events.back().has_state()) return crater::v1::JOB_STATE_UNSPECIFIED;
  return w.events.back().state().state();
}

// Whether a Slurm controller answers (scontrol ping), and why not.
inline bool SlurmReachable(std::string* why) {
  const auto r = craterd::RunCommand({"scontrol", "ping"}, std::chrono::seconds(20));
  if (r.exit_code == 0 && r.out.find("UP") != std::string::npos) return true;
  *why = r.error.empty() ? r.out + r.err : r.error;
  return false;
}

// One Slurm job as squeue shows it (state, and its Slurm id), found by the name craterd gives
// it; empty when Slurm does not list it (never submitted, or forgotten after MinJobAge).
struct SlurmJobView {
  std::string slurm_id;
  std::string state;
};
inline SlurmJobView SlurmJobOf(const std::string& job_id) {
  const auto r = craterd::RunCommand(
      {"squeue", "--me", "-h", "-t", "all", "-n", "crater-" + job_id, "-o", "%i|%T"},
      std::chrono::seconds(20));
  const std::string line = r.out.substr(0, r.out.find('\n'));
  const auto bar = line.find('|');
  if (r.exit_code != 0 || bar == std::string::npos) return {};
  return {line.substr(0, bar), line.substr(bar + 1)};
}

// A value-parameterised service test on top of a fixture (ServiceTest or one derived from it):
// GetParam() is the launcher.
template <class Fixture>
class WithLauncher : public Fixture, public ::testing::WithParamInterface<std::string> {
 protected:
  void SetUp() override {
    Fixture::SetUp();
    this->launcher_ = GetParam();
    if (this->launcher_ != "slurm") return;
    std::string why;
    if (SlurmReachable(&why)) return;
    const char* required = std::getenv("CRATER_REQUIRE_SLURM");
    if (required && std::string(required) == "1") {
      FAIL() << "CRATER_REQUIRE_SLURM=1 but no Slurm cluster answers: " << why;
    }
    GTEST_SKIP() << "no Slurm cluster reachable (scontrol ping: " << why
                 << "); deploy/slurm/start_cluster.sh starts one, then export SLURM_CONF";
  }

  void TearDown() override {
    if (this->launcher_ == "slurm") CancelSlurmJobs();
    Fixture::TearDown();
  }

  // Nothing a failed Slurm test submitted may outlive it: its jobs run in this test's data
  // directory.
  void CancelSlurmJobs() const {
    const auto r =
        craterd::RunCommand({"squeue", "--me", "-h", "-o", "%i|%Z"}, std::chrono::seconds(20));
    std::istringstream lines(r.out);
    for (std::string line; std::getline(lines, line);) {
      const auto bar = line.find('|');
      if (bar != std::string::npos &&
          line.find(this->data_dir_.string(), bar) != std::string::npos) {
        craterd::RunCommand({"scancel", "--signal=KILL", "--full", line.substr(0, bar)},
                            std::chrono::seconds(20));
      }
    }
  }
};

// "local" and "slurm", named so (a CTest filter puts the Slurm ones on the cluster's lock).
inline std::string LauncherName(const ::testing::TestParamInfo<std::string>& info) {
  return info.param;
}

}  // namespace service_test
