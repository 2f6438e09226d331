// crater: the command-line client of craterd. `crater --help` lists the commands (the table
// kCommands below), `crater COMMAND --help` one command's usage; study commands are in
// crater_study.hpp. Unknown options are errors (exit 2), never ignored.
// The server and token come from --server/--token, else CRATER_SERVER/CRATER_TOKEN, else a
// JSON config file {"server": "...", "token": "..."} (--config FILE, CRATER_CONFIG, or
// ~/.config/crater/client.json). --tls talks TLS with the system's roots, --ca FILE with that
// PEM's (the server's certificate or its CA); the config file may say "ca" too.
// Exit codes (for scripts): 0 ok, 2 usage, 3 invalid input, 4 not authenticated, 5 no such job,
// 6 not allowed, 7 server unreachable, 8 the job FAILED, 9 the job was CANCELLED, 1 other.
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <grpcpp/grpcpp.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "command_args.hpp"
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

int get(Session& s, const std::string& job_id, bool json) {
  v1::GetJobRequest request;
  request.set_job_id(job_id);
  v1::Job job;
  check(s.stub().GetJob(s.context().get(), request, &job));
  v1::RunSummary summary;
  if (job.state() == v1::SUCCEEDED) {
    v1::GetResultRequest result_request;
    result_request.set_job_id(job_id);
    check(s.stub().GetResult(s.context().get(), result_request, &summary));
  }
  if (json) {
    // One object: the job, and its summary once it SUCCEEDED (null before).
    std::printf("{\"job\": %s, \"summary\": %s}\n", crater_cli::to_json(job).c_str(),
                job.state() == v1::SUCCEEDED ? crater_cli::to_json(summary).c_str() : "null");
    return 0;
  }
  print_job(job);
  if (job.resumes() > 0) {  // issue 28: a run that survived its solver's death says so
    std::printf("resumed %d time(s) from a checkpoint, last from %s\n", job.resumes(),
                job.resumed_from().c_str());
  }
  if (job.state() != v1::SUCCEEDED) return 0;
  std::printf("delta = %.2f mm, D_c = %.1f mm, t_c = %.1f ms, %d grains, %.3g particle-steps/s\n",
              1e3 * summary.penetration_depth_m(), 1e3 * summary.crater_diameter_m(),
              1e3 * summary.stopping_time_s(), summary.grains(),
              summary.particle_steps_per_second());
  for (const auto& w : summary.warnings()) std::printf("warning: %s\n", w.c_str());
  return 0;
}

int fetch(Session& s, const std::string& job_id, std::string out, bool xmf) {
  if (out.empty()) out = job_id + (xmf ? ".xmf" : ".h5");
  const auto got = crater_cli::download(
      s, job_id, xmf ? v1::DownloadResultRequest::RESULT_XMF : v1::DownloadResultRequest::RESULT_H5,
      out);
  std::printf(
      "%s: %llu bytes%s, sha256 %s\n", out.c_str(), static_cast<unsigned long long>(got.bytes),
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
  const std::filesystem::path exe =
      std::filesystem::weakly_canonical(std::filesystem::path(argv0)).parent_path();
  std::string python_dir = CRATER_PYTHON_DIR;  // the source tree's client/python, set by CMake
  if (!std::filesystem::exists(python_dir))
    python_dir = (exe / ".." / "share" / "crater" / "python").string();
  ::setenv("PYTHONPATH", python_dir.c_str(), 1);
  // Files only: the command line, not the library, picks matplotlib's backend.
  ::setenv("MPLBACKEND", "Agg", 1);
  const std::vector<std::string> command = {
      "/usr/bin/python3", "-m", "crater_client.plots", result, "--out", dir};
  if (run_program(command) != 0)
    throw CliError{1, "plotting failed: /usr/bin/python3 -m crater_client.plots " + result};
  return 0;
}

// The commands, in the order `crater --help` lists them (deploy/crater-completion.bash too).
const std::vector<crater_cli::CommandSpec> kCommands = {
    {"submit",
     {"SPEC.json"},
     {"--request-id ID"},
     {"--watch"},
     "submit an impact scene (and follow it live with --watch)"},
    {"watch", {"JOB"}, {}, {}, "follow a job live until it ends"},
    {"list", {}, {"--state STATE"}, {"--json"}, "your jobs, newest first"},
    {"get", {"JOB"}, {}, {"--json"}, "a job's state and, when done, its summary"},
    {"cancel", {"JOB"}, {}, {}, "cancel a queued or running job"},
    {"fetch",
     {"JOB"},
     {"-o FILE"},
     {"--xmf"},
     "download result.h5 (default JOB.h5; --xmf: the ParaView sidecar), SHA-256 checked, resumed"},
    {"plot", {"JOB"}, {"-o DIR"}, {}, "fetch the result and draw its plots into DIR"},
    {"prepare-bed",
     {"SPEC.json"},
     {"--request-id ID"},
     {"--watch"},
     "prepare (and share) the scene's bed"},
    {"beds", {}, {}, {}, "the prepared beds"},
    {"study", {"COMMAND"}, {}, {}, "parameter studies: crater study --help"},
};

void print_jobs_json(Session& s, v1::ListJobsRequest request) {
  std::string items;
  do {
    v1::ListJobsResponse page;
    check(s.stub().ListJobs(s.context().get(), request, &page));
    for (const auto& job : page.jobs())
      items += (items.empty() ? "" : ", ") + crater_cli::to_json(job);
    request.set_page_token(page.next_page_token());
  } while (!request.page_token().empty());
  std::printf("{\"jobs\": [%s]}\n", items.c_str());
}

int list(Session& s, const crater_cli::CommandArgs& a) {
  v1::ListJobsRequest request;
  const std::string state = a.value("--state");
  v1::JobState parsed;
  if (!state.empty()) {
    if (!v1::JobState_Parse(state, &parsed)) {
      throw CliError{2, "list --state: one of QUEUED, RUNNING, SUCCEEDED, FAILED, CANCELLED"};
    }
    request.set_state(parsed);
  }
  if (a.has("--json")) {
    print_jobs_json(s, request);
    return 0;
  }
  do {
    v1::ListJobsResponse page;
    check(s.stub().ListJobs(s.context().get(), request, &page));
    for (const auto& job : page.jobs()) print_job(job);
    request.set_page_token(page.next_page_token());
  } while (!request.page_token().empty());
  return 0;
}

template <class Request>
Request spec_request(const crater_cli::CommandArgs& a) {
  Request request;
  request.set_spec_json(read_file(a.positional[0]));
  request.set_request_id(a.value("--request-id"));
  return request;
}

int run(const std::string& command, const crater_cli::CommandArgs& a, Session& s,
        const char* argv0) {
  const std::string id = a.positional.empty() ? "" : a.positional[0];
  if (command == "submit" || command == "prepare-bed") {
    v1::Job job;
    if (command == "submit") {
      check(
          s.stub().SubmitImpact(s.context().get(), spec_request<v1::SubmitImpactRequest>(a), &job));
    } else {
      check(s.stub().PrepareBed(s.context().get(), spec_request<v1::PrepareBedRequest>(a), &job));
    }
    print_job(job);
    return a.has("--watch") ? crater_cli::watch(s, job.id()) : 0;
  }
  if (command == "beds") {
    v1::ListBedsResponse beds;
    check(s.stub().ListBeds(s.context().get(), v1::ListBedsRequest(), &beds));
    for (const auto& bed : beds.beds()) {
      std::printf("%s  %8lld grains  phi %.4f  height %.1f mm  container %.0f mm\n",
                  bed.bed_hash().c_str(), static_cast<long long>(bed.grains()),
                  bed.packing_fraction(), 1e3 * bed.bed_height_m(),
                  1e3 * bed.container_diameter_m());
    }
    return 0;
  }
  if (command == "watch") return crater_cli::watch(s, id);
  if (command == "get") return get(s, id, a.has("--json"));
  if (command == "fetch") return fetch(s, id, a.value("-o"), a.has("--xmf"));
  if (command == "plot") return plot(s, id, a.value("-o"), argv0);
  if (command == "list") return list(s, a);
  if (command == "cancel") {
    v1::CancelJobRequest request;
    request.set_job_id(id);
    v1::Job job;
    check(s.stub().CancelJob(s.context().get(), request, &job));
    print_job(job);
    return 0;
  }
  throw CliError{1, "command " + command + " is listed but not implemented"};
}

std::string usage_text() {
  return "usage: crater [--server HOST:PORT] [--token TOKEN] [--config FILE] [--tls] [--ca FILE] "
         "COMMAND ...\n"
         "commands (crater COMMAND --help for one):\n" +
         crater_cli::command_list(kCommands) +
         "the server and token: --server/--token, else CRATER_SERVER/CRATER_TOKEN, else the JSON\n"
         "config file {\"server\": ..., \"token\": ..., \"ca\": ...} (--config FILE, "
         "CRATER_CONFIG,\n"
         "~/.config/crater/client.json); default server 127.0.0.1:50151\n"
         "exit codes: 0 ok, 1 other failure, 2 usage, 3 invalid input, 4 not authenticated,\n"
         "5 no such job or study, 6 not allowed, 7 server unreachable, 8 the job or study FAILED,\n"
         "9 it was CANCELLED\n"
         "crater --version: the version\n";
}

struct GlobalFlags {
  std::string server, token, ca, config;
  bool tls = false;
};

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

// The connection: flags, then the environment, then the config file, then the default.
crater_cli::Connection connection_of(const GlobalFlags& flags) {
  crater_cli::Connection connection{"127.0.0.1:50151", "", false, ""};
  const char* env_config = std::getenv("CRATER_CONFIG");
  const char* home = std::getenv("HOME");
  if (!flags.config.empty() || env_config) {
    read_config(flags.config.empty() ? env_config : flags.config, true, connection);
  } else if (home) {
    read_config(std::string(home) + "/.config/crater/client.json", false, connection);
  }
  if (const char* e = std::getenv("CRATER_SERVER")) connection.server = e;
  if (const char* e = std::getenv("CRATER_TOKEN")) connection.token = e;
  if (!flags.server.empty()) connection.server = flags.server;
  if (!flags.token.empty()) connection.token = flags.token;
  if (!flags.ca.empty()) connection.ca_file = flags.ca;
  connection.tls = flags.tls || !connection.ca_file.empty();
  return connection;
}

// The connection flags (anywhere on the line, as before commands had options of their own)
// are taken out; --help before the command and --version answer at once. Returns the exit code
// when there is nothing more to do.
std::optional<int> read_global_flags(int argc, char** argv, GlobalFlags* flags,
                                     std::vector<std::string>* words) {
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--server" || a == "--token" || a == "--config" || a == "--ca") {
      if (k + 1 >= argc) throw CliError{2, a + " needs a value\n" + usage_text()};
      (a == "--server"  ? flags->server
       : a == "--token" ? flags->token
       : a == "--ca"    ? flags->ca
                        : flags->config) = argv[++k];
    } else if (a == "--tls") {
      flags->tls = true;
    } else if (a == "--version") {
      std::printf("crater %s\n", CRATER_VERSION);
      return 0;
    } else if ((a == "--help" || a == "-h") && words->empty()) {
      std::fputs(usage_text().c_str(), stdout);
      return 0;
    } else if (words->empty() && a.size() > 1 && a[0] == '-') {
      throw CliError{2, "unknown option " + a + "\n" + usage_text()};
    } else {
      words->push_back(a);
    }
  }
  if (words->empty()) throw CliError{2, "no command given\n" + usage_text()};
  return std::nullopt;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    GlobalFlags flags;
    std::vector<std::string> words;
    if (const auto code = read_global_flags(argc, argv, &flags, &words)) return *code;
    const std::string& command = words[0];
    const crater_cli::CommandSpec* spec = crater_cli::find_command(kCommands, command);
    if (spec == nullptr) throw CliError{2, "unknown command " + command + "\n" + usage_text()};
    const std::vector<std::string> rest(words.begin() + 1, words.end());
    if (command == "study") {
      // Its own table of commands: parsed (and --help answered) before any connection.
      const auto study = crater_cli::parse_study_command(rest);
      if (!study) return 0;
      Session session(connection_of(flags));
      return crater_cli::run_study_command(*study, session.channel(), session.token());
    }
    const auto args = crater_cli::parse_command(*spec, rest);
    if (!args) return 0;
    Session session(connection_of(flags));
    return run(command, *args, session, argv[0]);
  } catch (const CliError& e) {
    std::fprintf(stderr, "crater: %s\n", e.message.c_str());
    return e.code;
  }
}
