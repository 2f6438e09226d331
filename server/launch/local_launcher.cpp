#include "server/launch/local_launcher.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "server/launch/slurm_commands.hpp"
#include "server/launch/spawn_arguments.hpp"

namespace craterd {
namespace {

// The signal that asks a job to stop with a checkpoint. crater-solve takes SIGTERM; mpirun must
// get SIGUSR1, the one signal Open MPI 4.1 forwards to every rank at once (a SIGTERM to mpirun
// reaches the ranks 1 s late and is followed by SIGKILL 1 s later, too soon for a large bed's
// checkpoint: solver/crater/observers/stop_signal.hpp), if the solver stops on it: solvers before
// 0.4.1 (a campaign keeps the one it started with) are killed by it, so they get SIGTERM, which
// lets a small run checkpoint inside mpirun's 1 s. The solver's --help says which it takes.
int StopSignal(bool under_mpirun, bool solver_stops_on_usr1) {
  return under_mpirun && solver_stops_on_usr1 ? SIGUSR1 : SIGTERM;
}

bool StopsOnUsr1(const std::string& solver_path) {
  const CommandResult help = RunCommand({solver_path, "--help"}, std::chrono::seconds(30));
  return help.exit_code == 0 && help.out.find("SIGUSR1") != std::string::npos;
}

// The directory after "--out" in a NUL-separated command line, as an absolute path without
// links, or empty: the job a process runs, however the path was spelled when it was started.
std::filesystem::path OutDirectory(const std::string& command) {
  std::vector<std::string> args;
  for (std::size_t start = 0; start < command.size();) {
    const std::size_t end = std::min(command.find('\0', start), command.size());
    args.push_back(command.substr(start, end - start));
    start = end + 1;
  }
  for (std::size_t i = 0; i + 1 < args.size(); ++i) {
    std::error_code error;
    if (args[i] == "--out") return std::filesystem::weakly_canonical(args[i + 1], error);
  }
  return {};
}

// The process group of one job; its leader (crater-solve or mpirun) is our child.
class ChildGroup : public SolverProcess {
 public:
  ChildGroup(pid_t pid, int stop_signal) : pid_(pid), stop_signal_(stop_signal) {}
  std::string handle() const override { return std::to_string(pid_); }
  bool Started() override { return true; }

  std::optional<ExitStatus> Poll() override {
    if (exit_) return exit_;
    int status = 0;
    const pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == 0 || (r < 0 && errno == EINTR)) return std::nullopt;
    ExitStatus s;
    s.known = r == pid_;
    if (s.known && WIFEXITED(status)) s.exit_code = WEXITSTATUS(status);
    if (s.known && WIFSIGNALED(status)) s.signal = WTERMSIG(status);
    // What an exited mpirun left in its group is of no use to anyone (its ranks have groups of
    // their own, and end when mpirun does).
    ::kill(-pid_, SIGKILL);
    exit_ = s;
    return exit_;
  }

  void Stop(bool force) override {
    if (!exit_) ::kill(-pid_, force ? SIGKILL : stop_signal_);
  }

 private:
  pid_t pid_;
  int stop_signal_;
  std::optional<ExitStatus> exit_;
};

// A job's process group started by an earlier daemon: we can signal it and see it end, but
// not collect its exit status (the outcome then comes from its event log).
class AdoptedGroup : public SolverProcess {
 public:
  AdoptedGroup(pid_t pgid, int stop_signal) : pgid_(pgid), stop_signal_(stop_signal) {}
  std::string handle() const override { return std::to_string(pgid_); }
  bool Started() override { return true; }

  std::optional<ExitStatus> Poll() override {
    if (!GroupAlive(pgid_)) return ExitStatus{};
    return std::nullopt;
  }

  void Stop(bool force) override { ::kill(-pgid_, force ? SIGKILL : stop_signal_); }

 private:
  // kill(-pgid, 0) is not enough: the solver is no longer our child, and an ended one stays a
  // zombie (still in its group) until its new parent reaps it — which an init that does not
  // reap, as in some containers, never does. So a group lives while a member is not a zombie.
  static bool GroupAlive(pid_t pgid) {
    if (::kill(-pgid, 0) != 0 && errno == ESRCH) return false;
    std::error_code error;
    for (std::filesystem::directory_iterator it("/proc", error), end; !error && it != end;
         it.increment(error)) {
      const std::string name = it->path().filename().string();
      if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
      std::ifstream file(it->path() / "stat");
      std::string stat((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
      // "pid (comm) state ppid pgrp ...": comm may hold spaces and parentheses.
      const auto close = stat.rfind(')');
      if (close == std::string::npos) continue;
      std::istringstream fields(stat.substr(close + 1));
      std::string state;
      long ppid = 0;
      long pgrp = 0;
      if (fields >> state >> ppid >> pgrp && pgrp == pgid && state != "Z" && state != "X")
        return true;
    }
    return false;
  }

  pid_t pgid_;
  int stop_signal_;
};

std::vector<std::string> Arguments(const LocalLauncherOptions& o, const LaunchRequest& r) {
  std::vector<std::string> args;
  if (o.ranks > 1) args = {o.mpirun_path, "-n", std::to_string(o.ranks)};
  args.insert(args.end(), {o.solver_path, "--spec", r.spec.string(), "--out", r.job_dir.string(),
                           "--events", r.events.string(), "--bed-cache", r.bed_cache.string()});
  if (r.bed_only) args.emplace_back("--bed-only");
  if (r.resume) args.insert(args.end(), {"--resume", r.job_dir.string()});
  return args;
}

// Owns the posix_spawn attribute objects for one spawn.
class SpawnSetup {
 public:
  explicit SpawnSetup(const LaunchRequest& r) {
    posix_spawn_file_actions_init(&actions_);
    posix_spawnattr_init(&attr_);
    posix_spawn_file_actions_addopen(&actions_, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions_, 1, r.stdout_path.c_str(),
                                     O_WRONLY | O_CREAT | O_APPEND, 0644);
    posix_spawn_file_actions_addopen(&actions_, 2, r.stderr_path.c_str(),
                                     O_WRONLY | O_CREAT | O_APPEND, 0644);
    // The daemon's sockets and SQLite file are none of the solver's business.
    posix_spawn_file_actions_addclosefrom_np(&actions_, 3);
    // Own process group (for group-wide signals); clean signal state, since the daemon blocks
    // SIGTERM/SIGINT for its signal thread and a blocked SIGTERM would make cancel a no-op.
    sigset_t empty;
    sigset_t defaults;
    sigemptyset(&empty);
    sigemptyset(&defaults);
    for (const int sig : {SIGTERM, SIGINT, SIGPIPE, SIGHUP}) sigaddset(&defaults, sig);
    posix_spawnattr_setflags(
        &attr_, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
    posix_spawnattr_setpgroup(&attr_, 0);
    posix_spawnattr_setsigmask(&attr_, &empty);
    posix_spawnattr_setsigdefault(&attr_, &defaults);
  }
  ~SpawnSetup() {
    posix_spawn_file_actions_destroy(&actions_);
    posix_spawnattr_destroy(&attr_);
  }
  SpawnSetup(const SpawnSetup&) = delete;
  SpawnSetup& operator=(const SpawnSetup&) = delete;

  const posix_spawn_file_actions_t* actions() const { return &actions_; }
  const posix_spawnattr_t* attr() const { return &attr_; }

 private:
  posix_spawn_file_actions_t actions_;
  posix_spawnattr_t attr_;
};

// /proc/<pid>/cmdline, to tell our solver from an unrelated process that reused its pid.
std::string CommandLine(pid_t pid) {
  std::ifstream file("/proc/" + std::to_string(pid) + "/cmdline", std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
}

}  // namespace

std::unique_ptr<SolverProcess> LocalLauncher::Launch(const LaunchRequest& request) {
  std::vector<std::string> args = Arguments(options_, request);
  std::vector<std::string> env = EnvironmentWith(options_.environment);
  std::vector<char*> argv = Pointers(args);
  std::vector<char*> envp = Pointers(env);
  const SpawnSetup setup(request);
  pid_t pid = 0;
  // posix_spawnp: mpirun is usually found on PATH; the solver path is absolute.
  const int rc =
      ::posix_spawnp(&pid, argv[0], setup.actions(), setup.attr(), argv.data(), envp.data());
  if (rc != 0) throw std::runtime_error("cannot start " + args[0] + ": " + std::strerror(rc));
  return std::make_unique<ChildGroup>(pid, StopSignal(options_.ranks > 1, SolverStopsOnUsr1()));
}

std::unique_ptr<SolverProcess> LocalLauncher::Adopt(const LaunchRequest& request,
                                                    const std::string& handle) {
  // Our handles are plain process group numbers; anything else is another backend's.
  pid_t pgid = 0;
  const auto [end, error] = std::from_chars(handle.data(), handle.data() + handle.size(), pgid);
  if (error != std::errc() || end != handle.data() + handle.size() || pgid <= 0) return nullptr;
  const std::string command = CommandLine(pgid);
  std::error_code error_code;
  const std::filesystem::path job_dir =
      std::filesystem::weakly_canonical(request.job_dir, error_code);
  const std::filesystem::path out = OutDirectory(command);
  if (out.empty() || out != job_dir) return nullptr;
  // The leader's argv[0] (up to the first NUL) tells mpirun from a single-rank solver, whatever
  // the ranks of today's config.
  const std::filesystem::path leader = command.substr(0, command.find('\0'));
  const std::filesystem::path mpirun = options_.mpirun_path;
  const bool under_mpirun = leader == mpirun || leader.filename() == mpirun.filename();
  return std::make_unique<AdoptedGroup>(pgid, StopSignal(under_mpirun, SolverStopsOnUsr1()));
}

bool LocalLauncher::SolverStopsOnUsr1() {
  std::call_once(probed_, [this] { solver_stops_on_usr1_ = StopsOnUsr1(options_.solver_path); });
  return solver_stops_on_usr1_;
}

}  // namespace craterd
