// craterd with the Slurm launcher only, against a real Slurm cluster (see
// service_test_support.hpp): a job over its wall-time limit, and a job that waits in Slurm's
// queue. The tests that run with both launchers are in test_service_craterd.cpp and
// test_service_faults.cpp.
#include "service_test_support.hpp"

namespace {

using namespace service_test;

using SlurmServiceTest = WithLauncher<ServiceTest>;
INSTANTIATE_TEST_SUITE_P(Slurm, SlurmServiceTest, ::testing::Values("slurm"), LauncherName);

// A bed that never settles runs its full max_settle_time: 10 s of simulated time, about 1.5
// million steps, many minutes of wall time even on an idle machine (tiny's own 1 s took 46 s on
// 2 ranks of an idle one, inside the limit), so it is always well past a 1-minute limit.
std::string EndlessSpec() {
  return TinySpec([](auto& s) {
    s.mutable_bed()->set_settle_energy_ratio(1e-12);
    s.mutable_bed()->set_max_settle_time(10.0);
  });
}

// Slurm checks limits about every 30 s: the job ends 60–90 s after it started, SIGTERM first
// (the solver stops without a result), FAILED with the reason in craterd, TIMEOUT in Slurm.
TEST_P(SlurmServiceTest, JobOverItsTimeLimitFailsWithTheReason) {
  slurm_config_ = "time_limit_minutes: 1 max_time_limit_minutes: 1";
  StartDaemon(/*ranks=*/2);
  Job job;
  ASSERT_TRUE(Submit(kAlice, EndlessSpec(), &job).ok());
  const auto start = std::chrono::steady_clock::now();
  const WatchResult watch = Watch(kAlice, job.id(), 0);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(watch.status.ok()) << watch.status.error_message();
  ASSERT_EQ(FinalState(watch), crater::v1::FAILED) << watch.events.back().DebugString();
  const std::string reason = watch.events.back().state().reason();
  EXPECT_NE(reason.find("time limit"), std::string::npos) << reason;
  EXPECT_GT(seconds, 55.0) << "not before the limit";
  int progress = 0;
  for (const auto& e : watch.events) progress += e.has_progress() ? 1 : 0;
  EXPECT_GT(progress, 0) << "the solver ran until the limit";
  Job ended;
  ASSERT_TRUE(GetJob(kAlice, job.id(), &ended).ok());
  EXPECT_EQ(ended.state(), crater::v1::FAILED);
  EXPECT_EQ(ended.reason(), reason);
  const SlurmJobView slurm = SlurmJobOf(job.id());
  EXPECT_EQ(slurm.state, "TIMEOUT") << "Slurm job " << slurm.slurm_id;
  EXPECT_EQ(SolverProcesses(JobDir(job.id())), 0) << "the solver is gone";
  EXPECT_NE(ReadText(JobDir(job.id()) / "slurm-job.sh").find("srun"), std::string::npos);
  crater::v1::GetResultRequest request;
  request.set_job_id(job.id());
  crater::v1::RunSummary summary;
  EXPECT_EQ(stub_->GetResult(As(kAlice).get(), request, &summary).error_code(),
            StatusCode::FAILED_PRECONDITION);
  std::printf("Slurm job %s: %s after %.1f s; craterd: FAILED \"%s\"\n", slurm.slurm_id.c_str(),
              slurm.state.c_str(), seconds, reason.c_str());
}

// While Slurm keeps a job PENDING (the node is taken by another job) craterd says QUEUED;
// cancelling it then ends it CANCELLED in both, and the solver never ran.
TEST_P(SlurmServiceTest, JobWaitingInSlurmIsQueuedAndCancels) {
  StartDaemon(/*ranks=*/2);
  // Every CPU of the cluster's partition, held by a job outside craterd.
  const auto blocker = craterd::RunCommand(
      {"sbatch", "--parsable", "--job-name=crater-test-blocker", "--exclusive",
       "--chdir=" + data_dir_.string(), "--output=/dev/null", "--wrap=sleep 120"},
      std::chrono::seconds(20));
  ASSERT_EQ(blocker.exit_code, 0) << blocker.err << blocker.error;
  const std::string blocker_id = *craterd::ParseSbatchJobId(blocker.out);
  Job job;
  ASSERT_TRUE(Submit(kAlice, TinySpec(), &job).ok());
  SlurmJobView slurm;
  for (int i = 0; i < 100 && slurm.state.empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    slurm = SlurmJobOf(job.id());
  }
  std::this_thread::sleep_for(std::chrono::seconds(2));  // a few polls of craterd
  EXPECT_EQ(SlurmJobOf(job.id()).state, "PENDING");
  Job waiting;
  ASSERT_TRUE(GetJob(kAlice, job.id(), &waiting).ok());
  EXPECT_EQ(waiting.state(), crater::v1::QUEUED);
  EXPECT_FALSE(waiting.has_start_time());

  Job cancelling;
  ASSERT_TRUE(Cancel(kAlice, job.id(), &cancelling).ok());
  const WatchResult watch = Watch(kAlice, job.id(), 0);
  ASSERT_EQ(FinalState(watch), crater::v1::CANCELLED);
  EXPECT_NE(watch.events.back().state().reason().find("alice"), std::string::npos);
  for (const auto& e : watch.events) {
    EXPECT_FALSE(e.has_state() && e.state().state() == crater::v1::RUNNING)
        << "the solver never started";
  }
  EXPECT_EQ(SlurmJobOf(job.id()).state, "CANCELLED");
  Job ended;
  ASSERT_TRUE(GetJob(kAlice, job.id(), &ended).ok());
  EXPECT_EQ(ended.state(), crater::v1::CANCELLED);
  EXPECT_FALSE(ended.has_start_time());
  craterd::RunCommand({"scancel", blocker_id}, std::chrono::seconds(20));
}

}  // namespace
