// craterd as a separate process (build/server/craterd --config FILE), for the tests that kill
// it or measure its memory apart from the test's own.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <fstream>
#include <string>

#include "service_test_support.hpp"

extern char** environ;

namespace service_test {

// build/server/craterd --config FILE as a child process, its output in a file.
class DaemonProcess {
 public:
  DaemonProcess(const fs::path& config, const fs::path& output) : output_(output) {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 1, output.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                     0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    std::string program = (fs::path(CRATER_BINARY_DIR) / "server" / "craterd").string();
    std::string flag = "--config";
    std::string file = config.string();
    char* argv[] = {program.data(), flag.data(), file.data(), nullptr};
    const int rc = posix_spawn(&pid_, program.c_str(), &actions, nullptr, argv, environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) pid_ = 0;
  }
  ~DaemonProcess() { Kill(SIGTERM); }
  DaemonProcess(const DaemonProcess&) = delete;
  DaemonProcess& operator=(const DaemonProcess&) = delete;

  pid_t pid() const { return pid_; }

  // The port from "craterd: listening on port N"; 0 when it did not say so within 30 s.
  int WaitForPort() const {
    const std::string marker = "craterd: listening on port ";
    for (int i = 0; i < 600 && pid_ > 0; ++i) {
      const std::string text = ReadText(output_);
      if (const auto at = text.find(marker);
          at != std::string::npos && text.find('\n', at) != std::string::npos) {
        return std::atoi(text.c_str() + at + marker.size());
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return 0;
  }

  // Sends the signal and reaps the process; returns its wait status.
  int Kill(int signal) {
    if (pid_ <= 0) return 0;
    ::kill(pid_, signal);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = 0;
    return status;
  }

 private:
  fs::path output_;
  pid_t pid_ = 0;
};

// A process's resident memory from /proc/PID/status, in kB: "VmRSS" now or "VmHWM" its peak.
inline long ProcessMemoryKb(pid_t pid, const std::string& field) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind(field + ":", 0) == 0) return std::stol(line.substr(field.size() + 1));
  }
  return -1;
}

}  // namespace service_test
