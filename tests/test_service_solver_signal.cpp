// A solver rank killed by a signal (issue 12): the job's reason says "killed by signal 9
// (SIGKILL)", not "exit code 137" followed by mpirun's banner, which stays in the job's
// solver.err only.
#include <signal.h>

#include "service_test_support.hpp"

namespace {

using namespace service_test;

// The crater-solve ranks (not mpirun) whose command line names the directory, rank 0 first
// (Open MPI puts OMPI_COMM_WORLD_RANK in each rank's environment).
std::vector<pid_t> SolverRanks(const fs::path& dir) {
  std::vector<pid_t> ranks;
  for (const auto& entry : fs::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::string comm = ReadText(entry.path() / "comm");
    if (comm.rfind("crater-solve", 0) != 0) continue;
    if (ReadText(entry.path() / "cmdline").find(dir.string()) == std::string::npos) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(name));
    std::string environment = ReadText(entry.path() / "environ");
    const bool rank0 =
        environment.find(std::string("OMPI_COMM_WORLD_RANK=0\0", 23)) != std::string::npos;
    ranks.insert(rank0 ? ranks.begin() : ranks.end(), pid);
  }
  return ranks;
}

class SolverSignalTest : public ServiceTest {
 protected:
  // Runs a 2-rank job, SIGKILLs one rank once it computes, and returns the reason the job
  // FAILED with (GetJob agrees with the stream).
  std::string KilledRankReason(int rank) {
    StartDaemon(/*ranks=*/2);
    Job job;
    EXPECT_TRUE(Submit(kAlice, TinySpec(), &job).ok());
    last_job_ = job.id();
    const WatchResult started =
        Watch(kAlice, job.id(), 0, [](const JobEvent& e) { return e.has_progress(); });
    if (started.events.empty() || !started.events.back().has_progress())
      return "<the solver did not run>";
    const std::vector<pid_t> ranks = SolverRanks(JobDir(job.id()));
    EXPECT_EQ(ranks.size(), 2u);
    if (ranks.size() != 2u || ::kill(ranks[static_cast<std::size_t>(rank)], SIGKILL) != 0)
      return "<no such rank>";
    const WatchResult rest = Watch(kAlice, job.id(), started.events.back().seq());
    EXPECT_EQ(FinalState(rest), crater::v1::FAILED);
    if (rest.events.empty()) return "<no end>";
    Job shown;
    EXPECT_TRUE(GetJob(kAlice, job.id(), &shown).ok());
    EXPECT_EQ(shown.reason(), rest.events.back().state().reason());
    return rest.events.back().state().reason();
  }

  std::string last_job_;

  void TearDown() override {
    for (int i = 0; i < 50 && SolverProcesses(data_dir_ / "jobs") > 0; ++i) {
      for (const pid_t pid : SolverRanks(data_dir_ / "jobs")) ::kill(pid, SIGKILL);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    ServiceTest::TearDown();
  }
};

TEST_F(SolverSignalTest, ARankKilledBySigkillIsReportedAsSuch) {
  // Rank 0 writes the log: killed, nothing but mpirun's exit status says what happened.
  const std::string reason = KilledRankReason(/*rank=*/0);
  RecordProperty("reason", reason);
  EXPECT_NE(reason.find("rank 0 was killed by signal 9 (SIGKILL)"), std::string::npos) << reason;
  EXPECT_EQ(reason.find("exit code"), std::string::npos) << reason;
  EXPECT_EQ(reason.find("mpirun"), std::string::npos)
      << "the banner stays in solver.err: " << reason;
  EXPECT_NE(ReadText(JobDir(last_job_) / "solver.err").find("signal 9"), std::string::npos)
      << "mpirun's banner is kept in the job's solver.err";
}

// Another rank: mpirun stops rank 0 with SIGTERM, which must not pass for a cancellation.
TEST_F(SolverSignalTest, AnotherRankKilledBySigkillIsReportedAsSuch) {
  const std::string reason = KilledRankReason(/*rank=*/1);
  RecordProperty("reason", reason);
  EXPECT_NE(reason.find("rank 1 was killed by signal 9 (SIGKILL)"), std::string::npos) << reason;
}

}  // namespace
