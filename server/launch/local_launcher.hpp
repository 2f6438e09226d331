// Runs crater-solve on this machine: directly for one rank, under mpirun for more. Each job
// gets its own process group, whose leader (the solver, or mpirun) a cancel signals: SIGTERM to
// the solver, SIGUSR1 to mpirun, which forwards it to the ranks (Open MPI puts each rank in a
// group of its own).
#pragma once

#include <map>
#include <mutex>
#include <string>

#include "server/launch/launcher.hpp"

namespace craterd {

struct LocalLauncherOptions {
  std::string solver_path;
  std::string mpirun_path = "mpirun";
  int ranks = 1;
  std::map<std::string, std::string> environment;  // added to the daemon's own
};

class LocalLauncher : public Launcher {
 public:
  explicit LocalLauncher(LocalLauncherOptions options) : options_(std::move(options)) {}

  std::unique_ptr<SolverProcess> Launch(const LaunchRequest& request) override;
  std::unique_ptr<SolverProcess> Adopt(const LaunchRequest& request,
                                       const std::string& handle) override;

 private:
  // Whether the solver stops on SIGUSR1 (0.4.1 on), asked once, at the first launch or adoption.
  bool SolverStopsOnUsr1();

  LocalLauncherOptions options_;
  std::once_flag probed_;
  bool solver_stops_on_usr1_ = false;
};

}  // namespace craterd
