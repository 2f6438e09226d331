// craterd with the Slurm launcher only, against a real Slurm cluster (see
// service_test_support.hpp): a job over its wall-time limit (requeued once to resume from its
// checkpoint, then failed by the limit), a running job requeued with scontrol (it resumes from
// its checkpoint), and a job that waits in Slurm's queue. The tests that run with both launchers
// are in test_service_craterd.cpp and test_service_faults.cpp.
#include <atomic>
#include <set>

#include "crater/io/checkpoint_file.hpp"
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

// Slurm holds a requeued job for 120 s (its BeginTime) before it may start again; this moves a
// requeued job of ours to now once it has waited 10 s, so that the tests need not wait. Not at
// once: started while its previous run is still being cleaned up (KillWait is 5 s here), Slurm
// kills the new run at its start ("Job credential revoked").
class StartRequeuedAtOnce {
 public:
  explicit StartRequeuedAtOnce(std::string job_id)
      : name_("crater-" + std::move(job_id)), thread_([this] { Run(); }) {}
  ~StartRequeuedAtOnce() {
    done_ = true;
    thread_.join();
  }
  StartRequeuedAtOnce(const StartRequeuedAtOnce&) = delete;
  StartRequeuedAtOnce& operator=(const StartRequeuedAtOnce&) = delete;
  int released() const { return released_; }
  bool requeued() const { return requeued_; }

 private:
  void Run() {
    bool pending = false;
    std::chrono::steady_clock::time_point pending_since;
    while (!done_) {
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
      const auto r = craterd::RunCommand({"squeue", "-h", "-n", name_, "-o", "%i|%T|%r"},
                                         std::chrono::seconds(20));
      const std::string line = r.out.substr(0, r.out.find('\n'));
      const auto bar = line.find('|');
      if (line.find("|PENDING|BeginTime") == std::string::npos || bar == std::string::npos) {
        pending = false;
        continue;
      }
      requeued_ = true;
      const auto now = std::chrono::steady_clock::now();
      if (!pending) pending_since = now;
      pending = true;
      if (now - pending_since < std::chrono::seconds(10)) continue;
      craterd::RunCommand({"scontrol", "update", "JobId=" + line.substr(0, bar), "StartTime=now"},
                          std::chrono::seconds(20));
      ++released_;
      pending = false;
    }
  }

  std::string name_;
  std::atomic<bool> done_{false};
  std::atomic<int> released_{0};
  std::atomic<bool> requeued_{false};
  std::thread thread_;
};

// The solver's own "resumed from step ..." progress events in a job's log.
std::vector<std::string> ResumedAt(const std::vector<JobEvent>& log) {
  std::vector<std::string> messages;
  for (const auto& e : log) {
    if (e.has_progress() && e.progress().message().find("resumed from step") != std::string::npos)
      messages.push_back(e.progress().message());
  }
  return messages;
}

// Slurm checks limits about every 30 s. Warned (SIGUSR1 to the batch script) at most half the
// limit before it, the solver checkpoints on SIGTERM and the job requeues itself; started again
// it resumes from its bed checkpoint, and with max_resumes (1) used up the next warning is
// ignored: the limit ends it, SIGTERM first (the solver stops without a result), FAILED with
// the reason in craterd, TIMEOUT in Slurm.
TEST_P(SlurmServiceTest, JobOverItsTimeLimitFailsWithTheReason) {
  slurm_config_ = "time_limit_minutes: 1 max_time_limit_minutes: 1";
  config_extra_ = "max_resumes: 1\n";
  StartDaemon(/*ranks=*/2);
  Job job;
  ASSERT_TRUE(Submit(kAlice, EndlessSpec(), &job).ok());
  const StartRequeuedAtOnce release(job.id());
  const auto start = std::chrono::steady_clock::now();
  const WatchResult watch = Watch(kAlice, job.id(), 0);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(watch.status.ok()) << watch.status.error_message();
  ASSERT_EQ(FinalState(watch), crater::v1::FAILED) << watch.events.back().DebugString();
  ExpectContiguous(watch.events, 1);
  const std::string reason = watch.events.back().state().reason();
  EXPECT_NE(reason.find("time limit"), std::string::npos) << reason;
  EXPECT_NE(reason.find("after 1 requeue"), std::string::npos) << reason;
  EXPECT_GT(seconds, 80.0) << "not before the limit of its second run";
  EXPECT_EQ(release.released(), 1) << "requeued once by its script";
  const auto resumed_at = ResumedAt(watch.events);
  ASSERT_EQ(resumed_at.size(), 1u) << "the solver resumed once";
  EXPECT_NE(resumed_at[0].find("of the bed's settle"), std::string::npos) << resumed_at[0];
  int progress = 0;
  for (const auto& e : watch.events) progress += e.has_progress() ? 1 : 0;
  EXPECT_GT(progress, 0) << "the solver ran until the limit";
  Job ended;
  ASSERT_TRUE(GetJob(kAlice, job.id(), &ended).ok());
  EXPECT_EQ(ended.state(), crater::v1::FAILED);
  EXPECT_EQ(ended.reason(), reason);
  EXPECT_EQ(ended.resumes(), 1);
  EXPECT_EQ(ended.resumed_from().rfind("bed step ", 0), 0u) << ended.resumed_from();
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

// A running job requeued with scontrol (as a preemption would): Slurm stops the solver with
// SIGTERM, it checkpoints, and when Slurm starts the job again the script resumes it from that
// checkpoint. craterd keeps it RUNNING meanwhile; it ends SUCCEEDED with its result, says it
// resumed once and from which step, and its log is one run: a watcher that resumes by seq sees
// every event once, each projectile sample and θ slice once.
TEST_P(SlurmServiceTest, RequeuedRunningJobResumesFromItsCheckpoint) {
  StartDaemon(/*ranks=*/1);
  Job job;
  ASSERT_TRUE(Submit(kAlice, TinySpec([](auto& s) {
                       s.mutable_stop()->set_max_time(0.04);
                       s.mutable_numerics()->set_checkpoint_interval(0.2);
                     }),
                     &job)
                  .ok());
  const fs::path dir = JobDir(job.id());
  const WatchResult before = Watch(kAlice, job.id(), 0, [&](const JobEvent& e) {
    return e.has_kinematics() && !crater::io::checkpoint_files(dir).empty();
  });
  ASSERT_FALSE(before.events.empty());
  ExpectContiguous(before.events, 1);
  const std::string slurm_id = SlurmJobOf(job.id()).slurm_id;
  const StartRequeuedAtOnce release(job.id());
  const auto requeue =
      craterd::RunCommand({"scontrol", "requeue", slurm_id}, std::chrono::seconds(20));
  ASSERT_EQ(requeue.exit_code, 0) << requeue.err;
  for (int i = 0; i < 100 && !release.requeued(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_TRUE(release.requeued()) << "Slurm requeued the job";
  std::this_thread::sleep_for(std::chrono::seconds(3));  // a few polls of craterd
  Job waiting;
  ASSERT_TRUE(GetJob(kAlice, job.id(), &waiting).ok());
  EXPECT_EQ(waiting.state(), crater::v1::RUNNING) << "requeued is not lost";
  EXPECT_EQ(SlurmJobOf(job.id()).state, "PENDING");

  const std::uint64_t last_seq = before.events.back().seq();
  const WatchResult after = Watch(kAlice, job.id(), last_seq);
  ASSERT_TRUE(after.status.ok()) << after.status.error_message();
  ExpectContiguous(after.events, last_seq + 1);
  ASSERT_EQ(FinalState(after), crater::v1::SUCCEEDED) << after.events.back().DebugString();
  EXPECT_TRUE(WaitUntilStored(job.id(), crater::v1::SUCCEEDED, std::chrono::seconds(10)));
  Job ended;
  ASSERT_TRUE(GetJob(kAlice, job.id(), &ended).ok());
  EXPECT_EQ(ended.resumes(), 1) << "the job says it was resumed once";
  EXPECT_EQ(ended.resumed_from().rfind("step ", 0), 0u) << ended.resumed_from();
  crater::v1::GetResultRequest request;
  request.set_job_id(job.id());
  crater::v1::RunSummary summary;
  EXPECT_TRUE(stub_->GetResult(As(kAlice).get(), request, &summary).ok());
  EXPECT_GT(summary.penetration_depth_m(), 0.0);

  const WatchResult whole = Watch(kAlice, job.id(), 0);
  ExpectContiguous(whole.events, 1);
  const auto resumed_at = ResumedAt(whole.events);
  ASSERT_EQ(resumed_at.size(), 1u) << "the solver resumed once";
  // "resumed from step N (t = … ms) of checkpoint-<N>.h5, taken on …" against the store's
  // "step <N> (checkpoint-<N>.h5)".
  const std::string& said = resumed_at[0];
  const std::size_t of = said.find(" of ") + 4;
  const std::string file = said.substr(of, said.find(',', of) - of);
  EXPECT_NE(ended.resumed_from().find("(" + file + ")"), std::string::npos)
      << "the daemon names the checkpoint the solver resumed from: " << ended.resumed_from()
      << " vs " << said;
  std::set<std::int64_t> samples, slices;
  std::size_t sample_count = 0, slice_count = 0;
  for (const auto& e : whole.events) {
    for (const auto step : e.kinematics().step()) samples.insert(step), ++sample_count;
    if (e.has_temperature()) slices.insert(e.temperature().step()), ++slice_count;
  }
  EXPECT_GT(sample_count, 0u);
  EXPECT_EQ(samples.size(), sample_count) << "each projectile sample streamed once";
  EXPECT_EQ(slices.size(), slice_count) << "each theta slice streamed once";
  EXPECT_EQ(release.released(), 1);
  EXPECT_EQ(SlurmJobOf(job.id()).state, "COMPLETED");
  std::printf("Slurm job %s requeued after seq %llu, %s; %zu events in all\n", slurm_id.c_str(),
              static_cast<unsigned long long>(last_seq), resumed_at[0].c_str(),
              whole.events.size());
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
