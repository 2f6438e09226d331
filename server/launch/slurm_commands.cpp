#include "server/launch/slurm_commands.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <regex>
#include <sstream>

#include "server/launch/spawn_arguments.hpp"

namespace craterd {
namespace {

using Clock = std::chrono::steady_clock;

// Reads both pipes until they close or the deadline passes; false on the deadline.
bool Drain(int out_fd, int err_fd, Clock::time_point deadline, CommandResult& result) {
  std::array<pollfd, 2> fds{{{out_fd, POLLIN, 0}, {err_fd, POLLIN, 0}}};
  std::array<std::string*, 2> sinks{&result.out, &result.err};
  int open = 2;
  char buffer[4096];
  while (open > 0) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    if (left <= 0) return false;
    const int ready = ::poll(fds.data(), fds.size(), static_cast<int>(left));
    if (ready < 0 && errno != EINTR) return false;
    for (std::size_t i = 0; i < fds.size(); ++i) {
      if (fds[i].fd < 0 || fds[i].revents == 0) continue;
      const ssize_t n = ::read(fds[i].fd, buffer, sizeof buffer);
      if (n > 0) {
        sinks[i]->append(buffer, static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        fds[i].fd = -1;  // poll ignores negative descriptors
        --open;
      }
    }
  }
  return true;
}

// Owns a pipe's two ends.
struct Pipe {
  int fd[2] = {-1, -1};
  Pipe() {
    if (::pipe2(fd, O_CLOEXEC) != 0) fd[0] = fd[1] = -1;
  }
  ~Pipe() {
    for (const int f : fd) {
      if (f >= 0) ::close(f);
    }
  }
  Pipe(const Pipe&) = delete;
  Pipe& operator=(const Pipe&) = delete;
  void CloseWrite() {
    ::close(fd[1]);
    fd[1] = -1;
  }
};

pid_t Spawn(std::vector<std::string> args, std::vector<std::string> env, const Pipe& out,
            const Pipe& err, int* spawn_error) {
  posix_spawn_file_actions_t actions;
  posix_spawnattr_t attr;
  posix_spawn_file_actions_init(&actions);
  posix_spawnattr_init(&attr);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, out.fd[1], 1);
  posix_spawn_file_actions_adddup2(&actions, err.fd[1], 2);
  // The daemon blocks SIGTERM/SIGINT for its signal thread; the command must not inherit that.
  sigset_t empty;
  sigemptyset(&empty);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK);
  posix_spawnattr_setsigmask(&attr, &empty);
  std::vector<char*> argv = Pointers(args);
  std::vector<char*> envp = Pointers(env);
  pid_t pid = 0;
  *spawn_error = ::posix_spawnp(&pid, argv[0], &actions, &attr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  return *spawn_error == 0 ? pid : -1;
}

std::string Trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return "";
  return s.substr(begin, s.find_last_not_of(" \t\r\n") - begin + 1);
}

}  // namespace

CommandResult RunCommand(const std::vector<std::string>& argv, std::chrono::milliseconds timeout,
                         const std::map<std::string, std::string>& environment) {
  CommandResult result;
  Pipe out;
  Pipe err;
  if (out.fd[0] < 0 || err.fd[0] < 0) {
    result.error = std::string("pipe: ") + std::strerror(errno);
    return result;
  }
  int spawn_error = 0;
  const pid_t pid = Spawn(argv, EnvironmentWith(environment), out, err, &spawn_error);
  if (pid < 0) {
    result.error = "cannot run " + argv.front() + ": " + std::strerror(spawn_error);
    return result;
  }
  out.CloseWrite();
  err.CloseWrite();
  const bool finished = Drain(out.fd[0], err.fd[0], Clock::now() + timeout, result);
  if (!finished) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!finished) {
    result.error =
        argv.front() + " did not finish within " + std::to_string(timeout.count()) + " ms";
  } else if (WIFEXITED(status)) {
    result.exit_code = WEXITSTATUS(status);
  } else {
    result.error = argv.front() + " was killed by signal " + std::to_string(WTERMSIG(status));
  }
  return result;
}

std::optional<std::string> ParseSbatchJobId(const std::string& out) {
  const std::string line = Trim(out.substr(0, out.find('\n')));
  const std::string id = line.substr(0, line.find(';'));
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  return id;
}

std::map<std::string, QueueEntry> ParseSqueue(const std::string& out) {
  std::map<std::string, QueueEntry> jobs;
  std::istringstream lines(out);
  std::string line;
  while (std::getline(lines, line)) {
    std::array<std::string::size_type, 4> bar{};
    std::string::size_type from = 0;
    bool complete = true;
    for (auto& b : bar) {
      b = line.find('|', from);
      complete = complete && b != std::string::npos;
      if (!complete) break;
      from = b + 1;
    }
    if (!complete) continue;  // not one of our lines (a warning, say)
    const auto field = [&](std::size_t i) {
      return line.substr(bar[i - 1] + 1, bar[i] - bar[i - 1] - 1);
    };
    std::string name = line.substr(bar[3] + 1);
    if (!name.empty() && name.back() == '|') name.pop_back();  // the format's last separator
    QueueEntry entry{field(1), field(2), std::atoi(field(3).c_str()), std::move(name)};
    jobs[Trim(line.substr(0, bar[0]))] = std::move(entry);
  }
  return jobs;
}

std::map<std::string, std::string> ParseScontrolJob(const std::string& out) {
  static const std::regex kKey(R"((^|\s)([A-Za-z][A-Za-z0-9_:/]*)=)");
  const std::string line = Trim(out.substr(0, out.find('\n')));
  std::map<std::string, std::string> fields;
  std::string key;
  std::string::size_type value_begin = 0;
  for (auto it = std::sregex_iterator(line.begin(), line.end(), kKey); it != std::sregex_iterator();
       ++it) {
    const auto& m = *it;
    if (!key.empty())
      fields[key] =
          Trim(line.substr(value_begin, static_cast<std::size_t>(m.position(0)) - value_begin));
    key = m.str(2);
    value_begin = static_cast<std::size_t>(m.position(0) + m.length(0));
  }
  if (!key.empty()) fields[key] = Trim(line.substr(value_begin));
  return fields;
}

SlurmPhase PhaseOf(const std::string& state) {
  // The first word: squeue and scontrol print "CANCELLED", other tools "CANCELLED by 0".
  const std::string s = state.substr(0, state.find(' '));
  static const char* const kWaiting[] = {"PENDING",     "REQUEUED",      "REQUEUE_HOLD",
                                         "REQUEUE_FED", "RESV_DEL_HOLD", "SPECIAL_EXIT"};
  static const char* const kEnded[] = {"COMPLETED", "FAILED",        "CANCELLED", "TIMEOUT",
                                       "NODE_FAIL", "OUT_OF_MEMORY", "BOOT_FAIL", "DEADLINE",
                                       "PREEMPTED", "REVOKED"};
  for (const char* w : kWaiting) {
    if (s == w) return SlurmPhase::kWaiting;
  }
  for (const char* e : kEnded) {
    if (s == e) return SlurmPhase::kEnded;
  }
  // RUNNING, CONFIGURING, COMPLETING, SUSPENDED, SIGNALING, STAGE_OUT, RESIZING, STOPPED: the
  // job holds its nodes and may still run the solver.
  return SlurmPhase::kRunning;
}

ExitStatus EndOf(const std::string& state, const std::string& exit_code,
                 const std::string& time_limit) {
  const std::string s = state.substr(0, state.find(' '));
  ExitStatus end;
  const auto colon = exit_code.find(':');
  try {
    end.exit_code = std::stoi(exit_code.substr(0, colon));
    if (colon != std::string::npos) end.signal = std::stoi(exit_code.substr(colon + 1));
    end.known = true;
  } catch (const std::exception&) {  // no ExitCode field: the exit code is unknown
  }
  if (s == "COMPLETED" || s == "FAILED") return end;
  if (s == "CANCELLED") {
    end.ended_by_batch_system = crater::v1::CANCELLED;
    end.batch_reason = "cancelled in Slurm (scancel outside craterd)";
    return end;
  }
  end.ended_by_batch_system = crater::v1::FAILED;
  if (s == "TIMEOUT") {
    end.batch_reason =
        "time limit" + (time_limit.empty() ? "" : " of " + time_limit) + " reached (Slurm TIMEOUT)";
  } else if (s == "NODE_FAIL") {
    end.batch_reason = "a node of the job failed (Slurm NODE_FAIL)";
  } else if (s == "OUT_OF_MEMORY") {
    end.batch_reason = "out of memory (Slurm OUT_OF_MEMORY)";
  } else {
    end.batch_reason = "Slurm ended the job: " + s;
  }
  return end;
}

}  // namespace craterd
