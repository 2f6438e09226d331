// craterd --config FILE [--check-config]: the shared impact service. SIGTERM or SIGINT shut it down
// gracefully; running solvers keep running and the next craterd re-attaches to them.
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "command_line.hpp"
#include "server/config/config.hpp"
#include "server/daemon.hpp"

namespace {

constexpr const char* kHelp =
    "The shared impact service: gRPC on the config's listen_address, the web dashboard on its\n"
    "dashboard port; SIGTERM or SIGINT shut it down (running solvers keep running and the next\n"
    "craterd re-attaches to them). docs/operations.md describes the config.\n"
    "  --config FILE   the config (text-format craterd.Config; deploy/craterd.example.conf)\n"
    "  --check-config  check the config and its directories, say what is wrong, start nothing\n"
    "  --help, -h      this text;  --version  the version\n"
    "exit codes: 0 shut down cleanly (with --check-config: the config is usable), 1 could not\n"
    "start (a bad config, an unwritable data_dir, the port in use), 2 bad arguments\n";

std::filesystem::path ExecutableDir(const char* argv0) {
  std::error_code error;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", error);
  return (error ? std::filesystem::absolute(argv0) : self).parent_path();
}

// A directory craterd must write into: created if missing, then a file written and removed.
void CheckWritable(const std::filesystem::path& dir, const std::string& field) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  const auto probe = dir / (".craterd-check-" + std::to_string(::getpid()));
  std::ofstream(probe) << "craterd --check-config\n";
  if (error || !std::filesystem::exists(probe)) {
    throw craterd::ConfigError(field + ": " + dir.string() +
                               " is not a directory craterd can write (as this user; under "
                               "systemd also the unit's ReadWritePaths)");
  }
  std::filesystem::remove(probe, error);
}

// --check-config: what starting would refuse, without starting (no port, no job store).
int CheckConfig(const std::string& path, const char* argv0) {
  try {
    const auto config = craterd::LoadConfigFile(path, ExecutableDir(argv0));
    CheckWritable(config.data_dir(), "data_dir");
    CheckWritable(config.bed_cache_dir(), "bed_cache_dir");
    if (config.log_file() != "-") {
      CheckWritable(std::filesystem::path(config.log_file()).parent_path(), "log_file");
    }
    if (::access(config.solver_path().c_str(), X_OK) != 0) {
      throw craterd::ConfigError("solver_path: " + config.solver_path() +
                                 " is not an executable file");
    }
    std::printf("craterd: %s is usable: %d user(s), data_dir %s, solver %s\n", path.c_str(),
                config.users_size(), config.data_dir().c_str(), config.solver_path().c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "craterd: %s\n", e.what());  // a config error names the file itself
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string config;
  bool check_only = false;
  crater::apps::CommandLine cli("craterd", "--config FILE [--check-config]", kHelp);
  cli.value("--config", &config);
  cli.flag("--check-config", &check_only);
  if (const auto code = cli.parse(argc, argv)) return *code;
  if (config.empty()) return cli.usage_error("--config is required");
  if (check_only) return CheckConfig(config, argv[0]);
  // Blocked before any thread starts, so that every thread inherits the mask and only the
  // sigwait below sees the signals.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  try {
    craterd::Daemon daemon(craterd::LoadConfigFile(config, ExecutableDir(argv[0])));
    daemon.Start();
    std::printf("craterd: listening on port %d\n", daemon.port());
    if (daemon.dashboard_port() > 0) {
      std::printf("craterd: dashboard on port %d\n", daemon.dashboard_port());
    }
    std::fflush(stdout);
    int signal = 0;
    sigwait(&stop_signals, &signal);
    std::printf("craterd: signal %d, shutting down\n", signal);
    std::fflush(stdout);
    daemon.Shutdown();
  } catch (const std::exception& e) {
    std::cerr << "craterd: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
