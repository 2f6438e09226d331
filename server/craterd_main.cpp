// craterd --config FILE: the shared impact service. SIGTERM or SIGINT shut it down gracefully;
// running solvers keep running and the next craterd re-attaches to them.
#include <signal.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>

#include "server/config.hpp"
#include "server/daemon.hpp"

namespace {

constexpr const char* kUsage = "usage: craterd --config FILE\n";

std::filesystem::path ExecutableDir(const char* argv0) {
  std::error_code error;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", error);
  return (error ? std::filesystem::absolute(argv0) : self).parent_path();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 || std::string(argv[1]) != "--config") {
    std::fputs(kUsage, argc == 2 && std::string(argv[1]) == "--help" ? stdout : stderr);
    return argc == 2 && std::string(argv[1]) == "--help" ? 0 : 2;
  }
  // Blocked before any thread starts, so that every thread inherits the mask and only the
  // sigwait below sees the signals.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  try {
    craterd::Daemon daemon(craterd::LoadConfigFile(argv[2], ExecutableDir(argv[0])));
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
