// craterd's local launcher stops a job so that it can write its checkpoint first (hardening at
// scale: a stop's checkpoint of a 10⁶-grain run takes ≈ 6 s). The solver here is a stand-in, a
// shell script that takes 3 s to "write its checkpoint" after SIGTERM or SIGUSR1 (the signals
// crater-solve stops on), run directly on 1 rank and under a real mpirun on 2; the same test body
// runs on both, launched and adopted (as after a daemon restart). With SIGTERM sent to mpirun,
// Open MPI 4.1 passes it on 1 s late and SIGKILLs the ranks 1 s later: the 2-rank cases fail.
// A stand-in whose --help does not name SIGUSR1 (a solver before 0.4.1) must get SIGTERM.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "server/launch/local_launcher.hpp"

namespace {

namespace fs = std::filesystem;
using craterd::ExitStatus;
using craterd::LaunchRequest;
using craterd::LocalLauncher;
using craterd::LocalLauncherOptions;
using craterd::SolverProcess;

constexpr auto kPatience = std::chrono::seconds(60);

// Marks each rank ready, then on a stop signal spends 3 s before its "checkpoint" and exit 4.
// Its --help names the signals it stops on, as crater-solve's does.
constexpr const char* kStandIn = R"(#!/bin/bash
[ "$1" = --help ] && { echo "exit codes: 4 stopped by SIGTERM, SIGINT or SIGUSR1"; exit 0; }
out=
while [ $# -gt 0 ]; do [ "$1" = --out ] && out=$2; shift; done
rank=${OMPI_COMM_WORLD_RANK:-0}
stop() { sleep 3; : > "$out/checkpoint-$rank"; exit 4; }
trap stop TERM USR1
touch "$out/ready-$rank"
while true; do sleep 0.1 & wait $!; done
)";

bool WaitFor(const std::function<bool()>& condition) {
  const auto deadline = std::chrono::steady_clock::now() + kPatience;
  while (!condition()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return true;
}

struct StopCase {
  int ranks;
  bool adopted;
};

class LocalLauncherStop : public ::testing::TestWithParam<StopCase> {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("crater-launcher-" + std::to_string(::getpid()) + "-" +
            std::to_string(GetParam().ranks) + (GetParam().adopted ? "-adopted" : ""));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "job");
    const fs::path script = dir_ / "stand-in-solver";
    std::ofstream(script) << kStandIn;
    fs::permissions(script, fs::perms::owner_all);
    options_.solver_path = script.string();
    options_.ranks = GetParam().ranks;
    options_.environment = {{"OMPI_ALLOW_RUN_AS_ROOT", "1"},
                            {"OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1"},
                            {"OMPI_MCA_rmaps_base_oversubscribe", "1"}};
    request_.job_id = "stand-in";
    request_.job_dir = dir_ / "job";
    request_.spec = dir_ / "job" / "spec.json";
    request_.events = dir_ / "job" / "events.log";
    request_.bed_cache = dir_ / "beds";
    request_.stdout_path = dir_ / "job" / "solver.log";
    request_.stderr_path = dir_ / "job" / "solver.err";
  }
  void TearDown() override {
    if (launched_ && !launched_->Poll()) launched_->Stop(/*force=*/true);
    fs::remove_all(dir_);
  }

  bool AllRanks(const std::string& prefix) const {
    for (int rank = 0; rank < GetParam().ranks; ++rank)
      if (!fs::exists(request_.job_dir / (prefix + std::to_string(rank)))) return false;
    return true;
  }

  bool AnyRank(const std::string& prefix) const {
    for (int rank = 0; rank < GetParam().ranks; ++rank)
      if (fs::exists(request_.job_dir / (prefix + std::to_string(rank)))) return true;
    return false;
  }

  fs::path dir_;
  LocalLauncherOptions options_;
  LaunchRequest request_;
  std::unique_ptr<SolverProcess> launched_;
};

TEST_P(LocalLauncherStop, EveryRankGetsTheStopAndTheTimeToCheckpoint) {
  LocalLauncher launcher(options_);
  launched_ = launcher.Launch(request_);
  ASSERT_TRUE(WaitFor([&] { return AllRanks("ready-"); })) << "the stand-in ranks did not start";
  SolverProcess* job = launched_.get();
  std::unique_ptr<SolverProcess> adopted;
  if (GetParam().adopted) {
    // A new launcher, as a restarted daemon has, finds the job by its handle.
    LocalLauncher restarted(options_);
    adopted = restarted.Adopt(request_, launched_->handle());
    ASSERT_NE(adopted, nullptr);
    job = adopted.get();
  }
  job->Stop(/*force=*/false);
  std::optional<ExitStatus> status;
  ASSERT_TRUE(WaitFor([&] { return (status = launched_->Poll()).has_value(); }))
      << "the job did not stop";
  EXPECT_TRUE(AllRanks("checkpoint-")) << "a rank was killed before its checkpoint";
  EXPECT_EQ(status->exit_code, 4);
  EXPECT_EQ(status->signal, 0);
}

// A solver from before 0.4.1 (a campaign keeps the one it started with) is killed by SIGUSR1:
// it must get SIGTERM, which mpirun passes on after 1 s, enough for a small run's checkpoint.
constexpr const char* kOldStandIn = R"(#!/bin/bash
[ "$1" = --help ] && { echo "exit codes: 4 stopped by SIGTERM or SIGINT"; exit 0; }
out=
while [ $# -gt 0 ]; do [ "$1" = --out ] && out=$2; shift; done
rank=${OMPI_COMM_WORLD_RANK:-0}
trap ': > "$out/checkpoint-$rank"; exit 4' TERM
touch "$out/ready-$rank"
while true; do sleep 0.1 & wait $!; done
)";

TEST_P(LocalLauncherStop, ASolverThatDoesNotStopOnUsr1GetsSigterm) {
  if (GetParam().adopted) GTEST_SKIP() << "an adopted job's signal is chosen as a launched one's";
  std::ofstream(options_.solver_path) << kOldStandIn;
  LocalLauncher launcher(options_);
  launched_ = launcher.Launch(request_);
  ASSERT_TRUE(WaitFor([&] { return AllRanks("ready-"); })) << "the stand-in ranks did not start";
  launched_->Stop(/*force=*/false);
  std::optional<ExitStatus> status;
  ASSERT_TRUE(WaitFor([&] { return (status = launched_->Poll()).has_value(); }));
  // SIGUSR1 would end every rank at once, with nothing written. After a SIGTERM mpirun ends the
  // job at the first rank's exit, so not every rank need get as far (0.4.1's ranks wait for
  // each other; this one does not), and mpirun itself exits 1; the daemon records the cancel.
  EXPECT_TRUE(AnyRank("checkpoint-")) << "every rank was ended by a signal it does not stop on";
}

INSTANTIATE_TEST_SUITE_P(RanksAndRestart, LocalLauncherStop,
                         ::testing::Values(StopCase{1, false}, StopCase{2, false},
                                           StopCase{1, true}, StopCase{2, true}),
                         [](const ::testing::TestParamInfo<StopCase>& p) {
                           return std::to_string(p.param.ranks) + "_ranks" +
                                  (p.param.adopted ? "_adopted" : "_launched");
                         });

}  // namespace
