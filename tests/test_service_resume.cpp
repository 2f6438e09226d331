// craterd resumes instead of failing (issue 28): the daemon and its solver's whole process group
// SIGKILLed mid-impact, after the solver wrote a checkpoint; a new craterd on the same data
// directory finds the RUNNING job's solver gone, announces the resume in the job's log and
// relaunches the solver with --resume; the job finishes SUCCEEDED, its log is one contiguous run
// of seqs, a watcher resuming from its last seq gets every later event once, and the projectile
// samples and θ slices are streamed once each. The same for a job killed while it prepares its
// bed (an impact job, which then runs its impact, and a PrepareBed job): it resumes from its bed
// checkpoint and its bed lands in the cache. And a study member killed mid-impact with its daemon:
// it resumes in place and the study completes with every member run once.
#include <signal.h>

#include <cstdio>
#include <functional>
#include <set>
#include <string>
#include <utility>

#include "crater/io/checkpoint_file.hpp"
#include "crater/spec/event_log.hpp"
#include "crater/v1/study.grpc.pb.h"
#include "daemon_process.hpp"
#include "service_test_support.hpp"

namespace {

using namespace service_test;

class ServiceResumeTest : public ServiceTest {
 protected:
  void TearDown() override {
    KillSolversUnder(data_dir_ / "jobs");
    ServiceTest::TearDown();
  }

  std::unique_ptr<DaemonProcess> StartDaemon(const fs::path& config, const std::string& name) {
    auto daemon = std::make_unique<DaemonProcess>(config, data_dir_ / name);
    const int port = daemon->WaitForPort();
    EXPECT_GT(port, 0) << ReadText(data_dir_ / name);
    Connect(port);
    return daemon;
  }

  // Kills the daemon, then the solver, once the job's impact runs and it has a checkpoint;
  // returns the last seq a watcher saw.
  std::uint64_t KillBothMidImpact(std::unique_ptr<DaemonProcess>& daemon, const std::string& id) {
    return KillBothOnceSeen(daemon, id, [&](const JobEvent& e) {
      return e.has_kinematics() && !crater::io::checkpoint_files(JobDir(id)).empty();
    });
  }

  // The same once the job settles its bed and has a bed checkpoint.
  std::uint64_t KillBothMidBed(std::unique_ptr<DaemonProcess>& daemon, const std::string& id) {
    return KillBothOnceSeen(daemon, id, [&](const JobEvent& e) {
      return e.has_progress() && e.progress().phase() == "settle" &&
             !crater::io::bed_checkpoint_files(JobDir(id)).empty();
    });
  }

  std::uint64_t KillBothOnceSeen(std::unique_ptr<DaemonProcess>& daemon, const std::string& id,
                                 const std::function<bool(const JobEvent&)>& seen) {
    const WatchResult running = Watch(kAlice, id, 0, seen);
    EXPECT_FALSE(running.events.empty());
    ExpectContiguous(running.events, 1);
    daemon->Kill(SIGKILL);
    daemon.reset();
    KillSolversUnder(data_dir_ / "jobs");
    EXPECT_EQ(SolverProcesses(JobDir(id)), 0);
    EXPECT_FALSE(fs::exists(JobDir(id) / "summary.json")) << "killed before the end";
    return running.events.empty() ? 0 : running.events.back().seq();
  }

  grpc::Status PrepareBed(const std::string& spec, Job* job) {
    crater::v1::PrepareBedRequest request;
    request.set_spec_json(spec);
    return stub_->PrepareBed(As(kAlice).get(), request, job);
  }

  // A job killed with its daemon mid-settle (after a bed checkpoint) and resumed by the next
  // daemon: it ends SUCCEEDED, resumed once from its bed checkpoint, its log contiguous, with no
  // checkpoint left and its bed in the cache. Returns the log.
  std::vector<JobEvent> ExpectResumedMidBed(const fs::path& config, const Job& job,
                                            std::unique_ptr<DaemonProcess>& first) {
    const std::uint64_t last_seq = KillBothMidBed(first, job.id());
    EXPECT_GT(last_seq, 0u);
    EXPECT_FALSE(crater::io::bed_checkpoint_files(JobDir(job.id())).empty());
    auto second = StartDaemon(config, "craterd-2.out");
    const WatchResult after = Watch(kAlice, job.id(), last_seq);
    EXPECT_TRUE(after.status.ok()) << after.status.error_message();
    ExpectContiguous(after.events, last_seq + 1);
    EXPECT_EQ(FinalState(after), crater::v1::SUCCEEDED);
    EXPECT_TRUE(WaitUntilStored(job.id(), crater::v1::SUCCEEDED, std::chrono::seconds(10)));
    Job resumed;
    EXPECT_TRUE(GetJob(kAlice, job.id(), &resumed).ok());
    EXPECT_EQ(resumed.resumes(), 1) << "the job says it was resumed once";
    EXPECT_EQ(resumed.resumed_from().rfind("bed step ", 0), 0u) << resumed.resumed_from();
    const auto log = crater::read_event_log(JobDir(job.id()) / "events.log");
    ExpectContiguous(log, 1);
    int announced = 0, resumed_at = 0;
    std::set<std::pair<std::string, std::int64_t>> progress;  // each (phase, step) once
    for (const auto& e : log) {
      if (e.has_progress() && e.progress().phase() == "resume") ++announced;
      if (e.has_progress() && e.progress().phase() != "resume" &&
          e.progress().message().find("resumed from step") == std::string::npos) {
        EXPECT_TRUE(progress.emplace(e.progress().phase(), e.progress().step()).second)
            << "progress streamed twice: " << e.progress().phase() << " step "
            << e.progress().step();
      }
      if (e.has_progress() &&
          e.progress().message().find("resumed from step") != std::string::npos) {
        ++resumed_at;
        EXPECT_NE(e.progress().message().find("of the bed's settle"), std::string::npos)
            << e.progress().message();
      }
    }
    EXPECT_EQ(announced, 1) << "the daemon announced one resume";
    EXPECT_EQ(resumed_at, 1) << "the solver said where it resumed";
    EXPECT_TRUE(crater::io::checkpoint_files(JobDir(job.id())).empty());
    EXPECT_TRUE(crater::io::bed_checkpoint_files(JobDir(job.id())).empty()) << "removed at the end";
    const crater::SceneConfig scene =
        crater::resolve(crater::scene_from_json(ReadText(JobDir(job.id()) / "spec.json"))).scene;
    EXPECT_TRUE(
        fs::exists(crater::cached_bed_file(data_dir_ / "beds", crater::bed_spec_hash(scene))))
        << "the bed is in the cache";
    second->Kill(SIGTERM);
    return log;
  }
};

std::string ResumableTiny() {
  return TinySpec([](auto& s) {
    s.mutable_stop()->set_max_time(0.04);
    s.mutable_numerics()->set_checkpoint_interval(0.2);
  });
}

TEST_F(ServiceResumeTest, KilledDaemonAndSolverResumeFromTheCheckpoint) {
  const fs::path config = data_dir_ / "craterd.conf";
  std::ofstream(config) << ConfigText(/*ranks=*/1);
  auto first = StartDaemon(config, "craterd-1.out");
  Job job;
  ASSERT_TRUE(Submit(kAlice, ResumableTiny(), &job).ok());
  const std::uint64_t last_seq = KillBothMidImpact(first, job.id());
  ASSERT_GT(last_seq, 0u);

  auto second = StartDaemon(config, "craterd-2.out");
  const WatchResult after = Watch(kAlice, job.id(), last_seq);
  ASSERT_TRUE(after.status.ok()) << after.status.error_message();
  ExpectContiguous(after.events, last_seq + 1);
  ASSERT_EQ(FinalState(after), crater::v1::SUCCEEDED) << after.events.back().DebugString();
  EXPECT_TRUE(WaitUntilStored(job.id(), crater::v1::SUCCEEDED, std::chrono::seconds(10)));
  Job resumed;
  ASSERT_TRUE(GetJob(kAlice, job.id(), &resumed).ok());
  EXPECT_EQ(resumed.resumes(), 1) << "the job says it was resumed once";
  EXPECT_NE(resumed.resumed_from().find("step "), std::string::npos) << resumed.resumed_from();

  const auto log = crater::read_event_log(JobDir(job.id()) / "events.log");
  ExpectContiguous(log, 1);
  int announced = 0, resumed_at = 0;
  std::set<std::int64_t> samples, slices;
  std::size_t sample_count = 0, slice_count = 0;
  for (const auto& e : log) {
    if (e.has_progress() && e.progress().phase() == "resume") ++announced;
    if (e.has_progress() && e.progress().message().find("resumed from step") != std::string::npos)
      ++resumed_at;
    for (const auto step : e.kinematics().step()) samples.insert(step), ++sample_count;
    if (e.has_temperature()) slices.insert(e.temperature().step()), ++slice_count;
  }
  EXPECT_EQ(announced, 1) << "the daemon announced one resume";
  EXPECT_EQ(resumed_at, 1) << "the solver said where it resumed";
  EXPECT_GT(sample_count, 0u);
  EXPECT_EQ(samples.size(), sample_count) << "each projectile sample streamed once";
  EXPECT_EQ(slices.size(), slice_count) << "each theta slice streamed once";
  EXPECT_TRUE(crater::io::checkpoint_files(JobDir(job.id())).empty()) << "removed at the end";
  std::printf("resumed after seq %llu: %zu events in all, %zu projectile samples, %zu slices\n",
              static_cast<unsigned long long>(last_seq), log.size(), sample_count, slice_count);
  second->Kill(SIGTERM);
}

// A job whose solver keeps dying with the daemon is resumed at most max_resumes times, then ends
// FAILED saying why, and the store keeps the count.
TEST_F(ServiceResumeTest, AJobThatKeepsDyingIsFailedAfterItsResumes) {
  const fs::path config = data_dir_ / "craterd.conf";
  std::ofstream(config) << ConfigText(/*ranks=*/1) << "max_resumes: 1\n";
  auto first = StartDaemon(config, "craterd-1.out");
  Job job;
  ASSERT_TRUE(Submit(kAlice, ResumableTiny(), &job).ok());
  const std::uint64_t last_seq = KillBothMidImpact(first, job.id());
  ASSERT_GT(last_seq, 0u);

  auto second = StartDaemon(config, "craterd-2.out");  // resume 1 of 1
  const WatchResult resumed = Watch(kAlice, job.id(), last_seq, [](const JobEvent& e) {
    return e.has_progress() && e.progress().phase() == "resume";
  });
  ASSERT_FALSE(resumed.events.empty());
  KillBothMidImpact(second, job.id());

  auto third = StartDaemon(config, "craterd-3.out");  // no resume left
  EXPECT_TRUE(WaitUntilStored(job.id(), crater::v1::FAILED, std::chrono::seconds(30)));
  Job failed;
  ASSERT_TRUE(GetJob(kAlice, job.id(), &failed).ok());
  EXPECT_EQ(failed.state(), crater::v1::FAILED);
  EXPECT_NE(failed.reason().find("not resumed again"), std::string::npos) << failed.reason();
  EXPECT_EQ(failed.resumes(), 1);
}

// An impact job killed while it prepares its bed resumes from the bed checkpoint, saves the bed
// and runs its impact.
TEST_F(ServiceResumeTest, AJobKilledWhilePreparingItsBedResumesFromTheBedCheckpoint) {
  const fs::path config = data_dir_ / "craterd.conf";
  std::ofstream(config) << ConfigText(/*ranks=*/1);
  auto first = StartDaemon(config, "craterd-1.out");
  Job job;
  ASSERT_TRUE(Submit(kAlice, ResumableTiny(), &job).ok());
  const auto log = ExpectResumedMidBed(config, job, first);
  std::size_t samples = 0;
  for (const auto& e : log) samples += static_cast<std::size_t>(e.kinematics().step_size());
  EXPECT_GT(samples, 0u) << "the impact ran after the resumed bed";
  EXPECT_TRUE(fs::exists(JobDir(job.id()) / "summary.json"));
}

// A PrepareBed job (kind BED, --bed-only) likewise.
TEST_F(ServiceResumeTest, ABedJobKilledWhilePreparingResumesFromTheBedCheckpoint) {
  const fs::path config = data_dir_ / "craterd.conf";
  std::ofstream(config) << ConfigText(/*ranks=*/1);
  auto first = StartDaemon(config, "craterd-1.out");
  Job job;
  ASSERT_TRUE(PrepareBed(ResumableTiny(), &job).ok());
  ExpectResumedMidBed(config, job, first);
  EXPECT_FALSE(fs::exists(JobDir(job.id()) / "summary.json")) << "a bed job runs no impact";
}

// A study of 2 members (2 drop heights on one bed), its daemon and the first member's solver
// SIGKILLed mid-impact after a checkpoint: the next daemon resumes that member from its checkpoint
// (once, its log contiguous, each projectile sample once), the other runs as usual, and the study
// ends SUCCEEDED with 2 members, each run once, and no other job.
TEST_F(ServiceResumeTest, AStudyMemberKilledWithItsDaemonResumesAndTheStudyCompletes) {
  const fs::path config = data_dir_ / "craterd.conf";
  std::ofstream(config) << ConfigText(/*ranks=*/1);
  auto first = StartDaemon(config, "craterd-1.out");
  auto studies = crater::v1::StudyService::NewStub(channel_);
  crater::v1::SubmitStudyRequest submit;
  const auto parsed = google::protobuf::util::JsonStringToMessage(
      "{\"base\": " + ResumableTiny() +
          R"(, "name": "resumed member", "axes": [{"path": "projectile.drop_height",
             "values": [0.02, 0.05]}]})",
      submit.mutable_study());
  ASSERT_TRUE(parsed.ok()) << parsed.ToString();
  crater::v1::Study study;
  ASSERT_TRUE(studies->SubmitStudy(As(kAlice).get(), submit, &study).ok());
  const auto get_study = [&] {
    crater::v1::GetStudyRequest request;
    request.set_study_id(study.id());
    crater::v1::Study got;
    EXPECT_TRUE(studies->GetStudy(As(kAlice).get(), request, &got).ok());
    return got;
  };
  std::string member;  // the member that runs first (one job at a time)
  for (int i = 0; i < 300 && member.empty(); ++i) {
    const crater::v1::Study now = get_study();
    for (const auto& m : now.members()) {
      Job job;
      if (!m.job_id().empty() && GetJob(kAlice, m.job_id(), &job).ok() &&
          job.state() == crater::v1::RUNNING)
        member = m.job_id();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  ASSERT_FALSE(member.empty()) << "no member started";
  const std::uint64_t last_seq = KillBothMidImpact(first, member);
  ASSERT_GT(last_seq, 0u);

  auto second = StartDaemon(config, "craterd-2.out");
  studies = crater::v1::StudyService::NewStub(channel_);
  const WatchResult after = Watch(kAlice, member, last_seq);
  ExpectContiguous(after.events, last_seq + 1);
  ASSERT_EQ(FinalState(after), crater::v1::SUCCEEDED) << after.events.back().DebugString();
  for (int i = 0; i < 600 && get_study().state() != crater::v1::SUCCEEDED; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const crater::v1::Study done = get_study();
  ASSERT_EQ(done.state(), crater::v1::SUCCEEDED) << done.reason();
  EXPECT_EQ(done.members_succeeded(), 2);
  std::set<std::string> jobs;
  for (const auto& m : done.members()) jobs.insert(m.job_id());
  EXPECT_EQ(jobs.size(), 2u);
  EXPECT_EQ(jobs.count(member), 1u) << "the killed member kept its job";
  crater::v1::ListJobsResponse listed;
  ASSERT_TRUE(stub_->ListJobs(As(kAlice).get(), crater::v1::ListJobsRequest(), &listed).ok());
  EXPECT_EQ(listed.jobs_size(), 2) << "no retry job";
  for (const auto& id : jobs) {
    Job job;
    ASSERT_TRUE(GetJob(kAlice, id, &job).ok());
    EXPECT_EQ(job.resumes(), id == member ? 1 : 0) << id;
    const auto log = crater::read_event_log(JobDir(id) / "events.log");
    ExpectContiguous(log, 1);
    int impacts = 0, summaries = 0, announced = 0;
    std::set<std::int64_t> samples;
    std::size_t sample_count = 0;
    for (const auto& e : log) {
      impacts += e.has_state() && e.state().state() == crater::v1::RUNNING &&
                 e.state().phase() == "impact";
      summaries += e.has_summary();
      announced += e.has_progress() && e.progress().phase() == "resume";
      for (const auto step : e.kinematics().step()) samples.insert(step), ++sample_count;
    }
    EXPECT_EQ(impacts, id == member ? 2 : 1) << "the resumed solver says RUNNING again: " << id;
    EXPECT_EQ(summaries, 1) << id;
    EXPECT_EQ(announced, id == member ? 1 : 0) << id;
    EXPECT_EQ(samples.size(), sample_count) << "each projectile sample once: " << id;
  }
  second->Kill(SIGTERM);
}

}  // namespace
