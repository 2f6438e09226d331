// crater: the command-line client of craterd.
//   crater [--server HOST:PORT] [--token TOKEN] [--tls] [--ca FILE] COMMAND ...
//     submit SPEC.json [--request-id ID] [--watch]   submit an impact (and follow it live)
//     watch JOB                                      follow a job live until it ends
//     list [--state STATE]                           your jobs, newest first
//     get JOB                                        a job's state and, when done, its summary
//     cancel JOB
//     fetch JOB [-o FILE] [--xmf]                    download result.h5 (default JOB.h5), SHA-256
//                                                    checked, resumed after a broken download
//     prepare-bed SPEC.json [--watch]                prepare (and share) the spec's bed
//     beds                                           the prepared beds
//     plot JOB [-o DIR]                              fetch the result and draw its plots in DIR
//     study submit|watch|get|list|cancel|table|fetch  parameter studies (crater_study.hpp)
// The server and token come from --server/--token, else CRATER_SERVER/CRATER_TOKEN, else a
// JSON config file {"server": "...", "token": "..."} (--config FILE, CRATER_CONFIG, or
// ~/.config/crater/client.json). --tls talks TLS with the system's roots, --ca FILE with that
// PEM's (the server's certificate or its CA); the config file may say "ca" too.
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
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "crater/v1/service.grpc.pb.h"
#include "crater_study.hpp"
#include "download.hpp"
#include "session.hpp"
#include "watch.hpp"

extern char** environ;

namespace {

namespace v1 = crater::v1;
using crater_cli::check;
using crater_cli::CliError;
using crater_cli::Session;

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

int fetch(Session& s, const std::string& job_id, std::string out, bool xmf) {
  if (out.empty()) out = job_id + (xmf ? ".xmf" : ".h5");
  const auto got = crater_cli::download(
      s, job_id, xmf ? v1::DownloadResultRequest::RESULT_XMF : v1::DownloadResultRequest::RESULT_H5, out);
  std::printf("%s: %llu bytes%s, sha256 %s\n", out.c_str(), static_cast<unsigned long long>(got.bytes),
              got.resumed > 0 ? (" (resumed after " + std::to_string(got.resumed) + ")").c_str() : "",
              got.sha256.c_str());
  return 0;
}

// Runs a program with an argument vector (no shell: paths with quotes or spaces stay paths);
// returns its exit status, or -1 when it could not run or was killed.
int run_program(const std::vector<std::string>& words) {
  std::vector<char*> argv;
  for (const auto& w : words) argv.push_back(const_cast<char*>(w.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

// Draws the plots with the Python package beside this program: crater_client.plots.
int plot(Session& s, const std::string& job_id, std::string dir, const char* argv0) {
  if (dir.empty()) dir = job_id;
  std::filesystem::create_directories(dir);
  const std::string result = (std::filesystem::path(dir) / "result.h5").string();
  fetch(s, job_id, result, false);
  const std::filesystem::path exe = std::filesystem::weakly_canonical(std::filesystem::path(argv0)).parent_path();
  std::string python_dir = CRATER_PYTHON_DIR;  // the source tree's client/python, set by CMake
  if (!std::filesystem::exists(python_dir)) python_dir = (exe / ".." / "share" / "crater" / "python").string();
  ::setenv("PYTHONPATH", python_dir.c_str(), 1);
  const std::vector<std::string> command = {"/usr/bin/python3", "-m", "crater_client.plots", result, "--out", dir};
  if (run_program(command) != 0) throw CliError{1, "plotting failed: /usr/bin/python3 -m crater_client.plots " + result};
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
    return flag("--watch") ? crater_cli::watch(s, job.id()) : 0;
  }
  if (command == "prepare-bed") {
    v1::PrepareBedRequest request;
    request.set_spec_json(read_file(arg(1)));
    request.set_request_id(option("--request-id"));
    v1::Job job;
    check(s.stub().PrepareBed(s.context().get(), request, &job));
    print_job(job);
    return flag("--watch") ? crater_cli::watch(s, job.id()) : 0;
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
  if (command == "watch") return crater_cli::watch(s, arg(1));
  if (command == "get") return get(s, arg(1));
  if (command == "fetch") return fetch(s, arg(1), option("-o"), flag("--xmf"));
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
    "usage: crater [--server HOST:PORT] [--token TOKEN] [--tls] [--ca FILE] COMMAND\n"
    "  submit SPEC.json [--request-id ID] [--watch] | watch JOB | list [--state STATE]\n"
    "  get JOB | cancel JOB | fetch JOB [-o FILE] [--xmf] | plot JOB [-o DIR] | prepare-bed SPEC.json [--watch] | beds\n"
    "  study submit STUDY.json [--request-id ID] [--watch] | study watch|get|cancel STUDY | study list\n"
    "  study table STUDY [--csv] [--points] | study fetch STUDY [-o FILE]\n"
    "server and token also from CRATER_SERVER and CRATER_TOKEN, or from a JSON config file\n"
    "{\"server\": ..., \"token\": ...} (--config FILE, CRATER_CONFIG, ~/.config/crater/client.json);\n"
    "default server 127.0.0.1:50151\n";

// Server and token from a JSON config file (protobuf's JSON parser: no hand-written one).
void read_config(const std::string& path, bool required, crater_cli::Connection& c) {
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
  if (fields.count("server")) c.server = fields.at("server").string_value();
  if (fields.count("token")) c.token = fields.at("token").string_value();
  if (fields.count("ca")) c.ca_file = fields.at("ca").string_value();
}

}  // namespace

int main(int argc, char** argv) {
  std::string flag_server, flag_token, flag_ca, config_path;
  bool flag_tls = false;
  std::vector<std::string> args;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if ((a == "--server" || a == "--token" || a == "--config" || a == "--ca") && k + 1 < argc) {
      (a == "--server" ? flag_server : a == "--token" ? flag_token : a == "--ca" ? flag_ca : config_path) = argv[++k];
    } else if (a == "--tls") {
      flag_tls = true;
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
    crater_cli::Connection connection{"127.0.0.1:50151", "", false, ""};
    const char* env_config = std::getenv("CRATER_CONFIG");
    const char* home = std::getenv("HOME");
    if (!config_path.empty() || env_config) {
      read_config(config_path.empty() ? env_config : config_path, true, connection);
    } else if (home) {
      read_config(std::string(home) + "/.config/crater/client.json", false, connection);
    }
    if (const char* e = std::getenv("CRATER_SERVER")) connection.server = e;
    if (const char* e = std::getenv("CRATER_TOKEN")) connection.token = e;
    if (!flag_server.empty()) connection.server = flag_server;
    if (!flag_token.empty()) connection.token = flag_token;
    if (!flag_ca.empty()) connection.ca_file = flag_ca;
    connection.tls = flag_tls || !connection.ca_file.empty();
    Session session(connection);
    return run(args, session, argv[0]);
  } catch (const CliError& e) {
    std::fprintf(stderr, "crater: %s\n", e.message.c_str());
    if (e.code == 2) std::fputs(kUsage, stderr);
    return e.code;
  }
}
