// crater: the command-line client of craterd.
//   crater [--server HOST:PORT] [--token TOKEN] COMMAND ...
//     submit SPEC.json [--request-id ID] [--watch]   submit an impact (and follow it live)
//     watch JOB                                      follow a job live until it ends
//     list [--state STATE]                           your jobs, newest first
//     get JOB                                        a job's state and, when done, its summary
//     cancel JOB
//     fetch JOB [-o FILE]                            download result.h5 (default JOB.h5)
//     prepare-bed SPEC.json [--watch]                prepare (and share) the spec's bed
//     beds                                           the prepared beds
//     plot JOB [-o DIR]                              fetch the result and draw its plots in DIR
//     study submit|watch|get|list|cancel|table|fetch  parameter studies (crater_study.hpp)
// The server and token come from --server/--token, else CRATER_SERVER/CRATER_TOKEN, else a
// JSON config file {"server": "...", "token": "..."} (--config FILE, CRATER_CONFIG, or
// ~/.config/crater/client.json).
// Exit codes (for scripts): 0 ok, 2 usage, 3 invalid input, 4 not authenticated, 5 no such job,
// 6 not allowed, 7 server unreachable, 8 the job FAILED, 9 the job was CANCELLED, 1 other.
#include <grpcpp/grpcpp.h>

#include <cstdio>
#include <filesystem>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <unistd.h>

#include "crater/v1/scene.pb.h"
#include "crater/v1/service.grpc.pb.h"
#include "crater_study.hpp"

namespace {

namespace v1 = crater::v1;

struct CliError {
  int code;
  std::string message;
};

int exit_code_of(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::INVALID_ARGUMENT:
    case grpc::StatusCode::ALREADY_EXISTS:
    case grpc::StatusCode::FAILED_PRECONDITION:
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return 3;
    case grpc::StatusCode::UNAUTHENTICATED: return 4;
    case grpc::StatusCode::NOT_FOUND: return 5;
    case grpc::StatusCode::PERMISSION_DENIED: return 6;
    case grpc::StatusCode::UNAVAILABLE:
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return 7;
    default: return 1;
  }
}

void check(const grpc::Status& status) {
  if (status.ok()) return;
  throw CliError{exit_code_of(status.error_code()), status.error_message()};
}

class Session {
 public:
  Session(const std::string& server, std::string token)
      : channel_(grpc::CreateChannel(server, grpc::InsecureChannelCredentials())),
        stub_(v1::ImpactService::NewStub(channel_)),
        token_(std::move(token)) {}

  std::unique_ptr<grpc::ClientContext> context() const {
    auto c = std::make_unique<grpc::ClientContext>();
    if (!token_.empty()) c->AddMetadata("authorization", "Bearer " + token_);
    return c;
  }
  v1::ImpactService::Stub& stub() { return *stub_; }
  const std::shared_ptr<grpc::Channel>& channel() const { return channel_; }
  const std::string& token() const { return token_; }

 private:
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::ImpactService::Stub> stub_;
  std::string token_;
};

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw CliError{3, "cannot read " + path};
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

const char* state_name(v1::JobState s) { return v1::JobState_Name(s).c_str(); }

void print_job(const v1::Job& job) {
  std::printf("%s  %-9s  %s%s%s\n", job.id().c_str(), state_name(job.state()), job.owner().c_str(),
              job.reason().empty() ? "" : "  ", job.reason().c_str());
}

// The live view: one line redrawn in place (progress bar, simulated time, speed, ETA and the
// projectile's depth, velocity and a_y/g), a new line for state changes.
class LiveView {
 public:
  explicit LiveView(double projectile_radius) : projectile_radius_(projectile_radius) {}

  void show(const v1::JobEvent& e) {
    switch (e.kind_case()) {
      case v1::JobEvent::kState:
        end_line();
        std::printf("[%llu] %s%s%s%s\n", static_cast<unsigned long long>(e.seq()), state_name(e.state().state()),
                    e.state().phase().empty() ? "" : " (", e.state().phase().c_str(),
                    e.state().phase().empty() ? "" : ")");
        if (!e.state().reason().empty()) std::printf("    reason: %s\n", e.state().reason().c_str());
        break;
      case v1::JobEvent::kProgress: progress_ = e.progress(); redraw(); break;
      case v1::JobEvent::kKinematics: kinematics_ = e.kinematics(); redraw(); break;
      case v1::JobEvent::kSummary: {
        end_line();
        const auto& s = e.summary();
        std::printf("delta = %.2f mm, D_c = %.1f mm (D_0 = %.1f mm), t_c = %.1f ms, a_y,peak = %.1f g\n",
                    1e3 * s.penetration_depth_m(), 1e3 * s.crater_diameter_m(),
                    1e3 * s.crater_diameter_zero_m(), 1e3 * s.stopping_time_s(), s.peak_acceleration_g());
        break;
      }
      default: break;
    }
    std::fflush(stdout);
  }
  void end_line() {
    if (open_) std::printf("\n");
    open_ = false;
  }

 private:
  void redraw() {
    const double f = progress_.fraction_done();
    const int filled = f < 0 ? 0 : static_cast<int>(f * 20 + 0.5);
    std::string bar = std::string(static_cast<std::size_t>(filled), '#') + std::string(static_cast<std::size_t>(20 - filled), '.');
    std::printf("\r%-6s [%s] t = %7.4f s  %6.0f steps/s  ETA %5.0f s", progress_.phase().c_str(), bar.c_str(),
                progress_.simulated_time_s(), progress_.steps_per_second(), progress_.eta_seconds());
    const int n = kinematics_.time_s_size();
    if (progress_.phase() == "impact" && n > 0) {
      // Depth of the projectile's bottom below the bed's surface (y = 0).
      const double depth = projectile_radius_ - kinematics_.position_m(3 * (n - 1) + 1);
      const double vy = kinematics_.velocity_m_s(3 * (n - 1) + 1);
      const double ay = kinematics_.acceleration_m_s2(3 * (n - 1) + 1);
      std::printf("  depth %6.2f mm  V_y %6.3f m/s  a_y/g %6.2f", 1e3 * depth, vy, ay / 9.81);
    }
    std::printf("   ");
    open_ = true;
  }
  double projectile_radius_;
  v1::Progress progress_;
  v1::KinematicsBatch kinematics_;
  bool open_ = false;
};

// The projectile's radius from the job's spec (the scene's default diameter when absent).
double projectile_radius_of(Session& s, const std::string& job_id) {
  v1::GetJobRequest request;
  request.set_job_id(job_id);
  v1::Job job;
  check(s.stub().GetJob(s.context().get(), request, &job));
  v1::SceneSpec spec;
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = true;
  if (!google::protobuf::util::JsonStringToMessage(job.spec_json(), &spec, options).ok() ||
      !spec.projectile().has_diameter()) {
    return 0.0075;
  }
  return 0.5 * spec.projectile().diameter();
}

int watch(Session& s, const std::string& job_id) {
  v1::WatchJobRequest request;
  request.set_job_id(job_id);
  LiveView view(projectile_radius_of(s, job_id));
  v1::JobState final_state = v1::JOB_STATE_UNSPECIFIED;
  for (int attempt = 0; attempt < 5; ++attempt) {  // resume from the last seq after a drop
    auto context = s.context();
    auto reader = s.stub().WatchJob(context.get(), request);
    v1::WatchJobResponse response;
    while (reader->Read(&response)) {
      if (!response.has_event()) continue;
      const v1::JobEvent& e = response.event();
      request.set_after_seq(e.seq());
      view.show(e);
      if (e.has_state()) final_state = e.state().state();
    }
    const grpc::Status status = reader->Finish();
    if (status.ok()) break;
    if (status.error_code() != grpc::StatusCode::UNAVAILABLE) check(status);
  }
  view.end_line();
  if (final_state == v1::FAILED) return 8;
  if (final_state == v1::CANCELLED) return 9;
  return 0;
}

int get(Session& s, const std::string& job_id) {
  v1::GetJobRequest request;
  request.set_job_id(job_id);
  v1::Job job;
  check(s.stub().GetJob(s.context().get(), request, &job));
  print_job(job);
  if (job.state() != v1::SUCCEEDED) return 0;
  v1::GetResultRequest result_request;
  result_request.set_job_id(job_id);
  v1::RunSummary summary;
  check(s.stub().GetResult(s.context().get(), result_request, &summary));
  std::printf("delta = %.2f mm, D_c = %.1f mm, t_c = %.1f ms, %d grains, %.3g particle-steps/s\n",
              1e3 * summary.penetration_depth_m(), 1e3 * summary.crater_diameter_m(),
              1e3 * summary.stopping_time_s(), summary.grains(), summary.particle_steps_per_second());
  return 0;
}

int fetch(Session& s, const std::string& job_id, std::string out) {
  if (out.empty()) out = job_id + ".h5";
  v1::DownloadResultRequest request;
  request.set_job_id(job_id);
  auto context = s.context();
  auto reader = s.stub().DownloadResult(context.get(), request);
  const std::string partial = out + ".part";
  std::ofstream file(partial, std::ios::binary);
  v1::ResultChunk chunk;
  std::uint64_t bytes = 0;
  while (reader->Read(&chunk)) {
    file.write(chunk.data().data(), static_cast<std::streamsize>(chunk.data().size()));
    bytes += chunk.data().size();
  }
  file.close();
  const grpc::Status status = reader->Finish();
  if (!status.ok()) std::remove(partial.c_str());
  check(status);
  if (std::rename(partial.c_str(), out.c_str()) != 0) throw CliError{1, "cannot write " + out};
  std::printf("%s: %llu bytes\n", out.c_str(), static_cast<unsigned long long>(bytes));
  return 0;
}

// Draws the plots with the Python package beside this program: crater_client.plots.
int plot(Session& s, const std::string& job_id, std::string dir, const char* argv0) {
  if (dir.empty()) dir = job_id;
  std::filesystem::create_directories(dir);
  fetch(s, job_id, (std::filesystem::path(dir) / "result.h5").string());
  const std::filesystem::path exe = std::filesystem::weakly_canonical(std::filesystem::path(argv0)).parent_path();
  std::string python_dir = CRATER_PYTHON_DIR;  // the source tree's client/python, set by CMake
  if (!std::filesystem::exists(python_dir)) python_dir = (exe / ".." / "share" / "crater" / "python").string();
  ::setenv("PYTHONPATH", python_dir.c_str(), 1);
  const std::string result = (std::filesystem::path(dir) / "result.h5").string();
  const std::string command = "/usr/bin/python3 -m crater_client.plots '" + result + "' --out '" + dir + "'";
  const int status = std::system(command.c_str());
  if (status != 0) throw CliError{1, "plotting failed: " + command};
  return 0;
}

int run(const std::vector<std::string>& a, Session& s, const char* argv0) {
  const std::string& command = a.at(0);
  auto arg = [&](std::size_t k) -> const std::string& {
    if (k >= a.size()) throw CliError{2, command + ": missing argument"};
    return a[k];
  };
  auto option = [&](const std::string& name) -> std::string {
    for (std::size_t k = 1; k + 1 < a.size(); ++k) if (a[k] == name) return a[k + 1];
    return "";
  };
  auto flag = [&](const std::string& name) {
    for (const auto& x : a) if (x == name) return true;
    return false;
  };
  if (command == "submit") {
    v1::SubmitImpactRequest request;
    request.set_spec_json(read_file(arg(1)));
    request.set_request_id(option("--request-id"));
    v1::Job job;
    check(s.stub().SubmitImpact(s.context().get(), request, &job));
    print_job(job);
    return flag("--watch") ? watch(s, job.id()) : 0;
  }
  if (command == "prepare-bed") {
    v1::PrepareBedRequest request;
    request.set_spec_json(read_file(arg(1)));
    request.set_request_id(option("--request-id"));
    v1::Job job;
    check(s.stub().PrepareBed(s.context().get(), request, &job));
    print_job(job);
    return flag("--watch") ? watch(s, job.id()) : 0;
  }
  if (command == "beds") {
    v1::ListBedsResponse beds;
    check(s.stub().ListBeds(s.context().get(), v1::ListBedsRequest(), &beds));
    for (const auto& bed : beds.beds()) {
      std::printf("%s  %8lld grains  phi %.4f  height %.1f mm  container %.0f mm\n", bed.bed_hash().c_str(),
                  static_cast<long long>(bed.grains()), bed.packing_fraction(), 1e3 * bed.bed_height_m(),
                  1e3 * bed.container_diameter_m());
    }
    return 0;
  }
  if (command == "study") {
    return crater_cli::run_study_command(std::vector<std::string>(a.begin() + 1, a.end()), s.channel(), s.token());
  }
  if (command == "watch") return watch(s, arg(1));
  if (command == "get") return get(s, arg(1));
  if (command == "fetch") return fetch(s, arg(1), option("-o"));
  if (command == "plot") return plot(s, arg(1), option("-o"), argv0);
  if (command == "cancel") {
    v1::CancelJobRequest request;
    request.set_job_id(arg(1));
    v1::Job job;
    check(s.stub().CancelJob(s.context().get(), request, &job));
    print_job(job);
    return 0;
  }
  if (command == "list") {
    v1::ListJobsRequest request;
    const std::string state = option("--state");
    v1::JobState parsed;
    if (!state.empty()) {
      if (!v1::JobState_Parse(state, &parsed)) throw CliError{2, "--state: one of QUEUED, RUNNING, SUCCEEDED, FAILED, CANCELLED"};
      request.set_state(parsed);
    }
    do {
      v1::ListJobsResponse page;
      check(s.stub().ListJobs(s.context().get(), request, &page));
      for (const auto& job : page.jobs()) print_job(job);
      request.set_page_token(page.next_page_token());
    } while (!request.page_token().empty());
    return 0;
  }
  throw CliError{2, "unknown command " + command};
}

constexpr const char* kUsage =
    "usage: crater [--server HOST:PORT] [--token TOKEN] COMMAND\n"
    "  submit SPEC.json [--request-id ID] [--watch] | watch JOB | list [--state STATE]\n"
    "  get JOB | cancel JOB | fetch JOB [-o FILE] | plot JOB [-o DIR] | prepare-bed SPEC.json [--watch] | beds\n"
    "  study submit STUDY.json [--request-id ID] [--watch] | study watch|get|cancel STUDY | study list\n"
    "  study table STUDY [--csv] [--points] | study fetch STUDY [-o FILE]\n"
    "server and token also from CRATER_SERVER and CRATER_TOKEN, or from a JSON config file\n"
    "{\"server\": ..., \"token\": ...} (--config FILE, CRATER_CONFIG, ~/.config/crater/client.json);\n"
    "default server 127.0.0.1:50151\n";

// Server and token from a JSON config file (protobuf's JSON parser: no hand-written one).
void read_config(const std::string& path, bool required, std::string& server, std::string& token) {
  std::ifstream in(path);
  if (!in) {
    if (required) throw CliError{2, "cannot read the config file " + path};
    return;
  }
  std::stringstream text;
  text << in.rdbuf();
  google::protobuf::Struct config;
  if (!google::protobuf::util::JsonStringToMessage(text.str(), &config).ok()) {
    throw CliError{2, path + ": not a JSON object"};
  }
  const auto& fields = config.fields();
  if (fields.count("server")) server = fields.at("server").string_value();
  if (fields.count("token")) token = fields.at("token").string_value();
}

}  // namespace

int main(int argc, char** argv) {
  std::string flag_server, flag_token, config_path;
  std::vector<std::string> args;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if ((a == "--server" || a == "--token" || a == "--config") && k + 1 < argc) {
      (a == "--server" ? flag_server : a == "--token" ? flag_token : config_path) = argv[++k];
    } else if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else {
      args.push_back(a);
    }
  }
  if (args.empty()) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  try {
    // Precedence: flags, then the environment, then the config file, then the default.
    std::string server = "127.0.0.1:50151", token;
    const char* env_config = std::getenv("CRATER_CONFIG");
    const char* home = std::getenv("HOME");
    if (!config_path.empty() || env_config) {
      read_config(config_path.empty() ? env_config : config_path, true, server, token);
    } else if (home) {
      read_config(std::string(home) + "/.config/crater/client.json", false, server, token);
    }
    if (const char* e = std::getenv("CRATER_SERVER")) server = e;
    if (const char* e = std::getenv("CRATER_TOKEN")) token = e;
    if (!flag_server.empty()) server = flag_server;
    if (!flag_token.empty()) token = flag_token;
    Session session(server, token);
    return run(args, session, argv[0]);
  } catch (const CliError& e) {
    std::fprintf(stderr, "crater: %s\n", e.message.c_str());
    if (e.code == 2) std::fputs(kUsage, stderr);
    return e.code;
  }
}
