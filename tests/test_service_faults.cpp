// craterd under faults and load: a daemon killed with SIGKILL mid-job and restarted (a real
// separate craterd process), 20 watchers plus a stalled one on one job, and two impacts on the
// same bed spec that must prepare it once.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cstdio>

#include "daemon_process.hpp"
#include "server/common/job_state.hpp"
#include "service_test_support.hpp"

namespace {

using namespace service_test;

using craterd::Ended;

class ServiceFaultTest : public ServiceTest {
 protected:
  void TearDown() override {
    daemon_.reset();
    // Nothing a failed test started may outlive it: solvers are in their own process groups.
    KillSolversUnder(data_dir_ / "jobs");
    ServiceTest::TearDown();
  }

  // Polls GetJob (no watch stream) until the job has ended.
  Job WaitUntilEnded(const std::string& id) {
    Job job;
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::minutes(3);
    while (std::chrono::steady_clock::now() < give_up) {
      if (GetJob(kAlice, id, &job).ok() && Ended(job.state())) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
    }
    return job;
  }

  grpc::Status Result(const std::string& id, crater::v1::RunSummary* summary) {
    crater::v1::GetResultRequest request;
    request.set_job_id(id);
    return stub_->GetResult(As(kAlice).get(), request, summary);
  }

  std::string Download(const std::string& id) {
    crater::v1::DownloadResultRequest request;
    request.set_job_id(id);
    auto context = As(kAlice);
    auto reader = stub_->DownloadResult(context.get(), request);
    crater::v1::ResultChunk chunk;
    std::string bytes;
    while (reader->Read(&chunk)) bytes += chunk.data();
    EXPECT_TRUE(reader->Finish().ok());
    return bytes;
  }
};

std::vector<std::uint64_t> Seqs(const std::vector<JobEvent>& events) {
  std::vector<std::uint64_t> seqs;
  for (const auto& e : events) seqs.push_back(e.seq());
  return seqs;
}

using LauncherFaultTest = WithLauncher<ServiceFaultTest>;
INSTANTIATE_TEST_SUITE_P(Launchers, LauncherFaultTest, ::testing::Values("local", "slurm"),
                         LauncherName);

// kill -9 of craterd while its solver runs: the solver (own process group, or a Slurm job)
// survives, a new craterd on the same data directory re-attaches to it (by process group, or
// by Slurm job id), the job finishes SUCCEEDED, and a watcher resuming from its last seq gets
// every later event exactly once.
TEST_P(LauncherFaultTest, SigkilledDaemonRestartsAndReattaches) {
  const fs::path config = data_dir_ / "craterd.conf";
  {
    std::ofstream file(config);
    file << ConfigText(/*ranks=*/1);
  }
  auto first = std::make_unique<DaemonProcess>(config, data_dir_ / "craterd-1.out");
  const int first_port = first->WaitForPort();
  ASSERT_GT(first_port, 0) << ReadText(data_dir_ / "craterd-1.out");
  Connect(first_port);

  Job job;
  ASSERT_TRUE(
      Submit(kAlice, TinySpec([](auto& s) { s.mutable_stop()->set_max_time(0.08); }), &job).ok());
  const WatchResult before =
      Watch(kAlice, job.id(), 0, [](const JobEvent& e) { return e.has_kinematics(); });
  ASSERT_FALSE(before.events.empty());
  ASSERT_TRUE(before.events.back().has_kinematics()) << "the impact is running";
  ExpectContiguous(before.events, 1);
  const std::uint64_t last_seq = before.events.back().seq();
  ASSERT_GT(SolverProcesses(JobDir(job.id())), 0);

  const int status = first->Kill(SIGKILL);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  first.reset();
  EXPECT_GT(SolverProcesses(JobDir(job.id())), 0) << "the solver outlives its daemon";
  if (launcher_ == "slurm") {
    EXPECT_EQ(SlurmJobOf(job.id()).state, "RUNNING");
  }
  const auto killed_at = std::chrono::steady_clock::now();

  DaemonProcess second(config, data_dir_ / "craterd-2.out");
  const int second_port = second.WaitForPort();
  ASSERT_GT(second_port, 0) << ReadText(data_dir_ / "craterd-2.out");
  Connect(second_port);
  Job during;
  ASSERT_TRUE(GetJob(kAlice, job.id(), &during).ok());
  std::printf("after the restart: job %s, last_seq %llu (watcher stopped at %llu), solver %s\n",
              crater::v1::JobState_Name(during.state()).c_str(),
              static_cast<unsigned long long>(during.last_seq()),
              static_cast<unsigned long long>(last_seq),
              SolverProcesses(JobDir(job.id())) > 0 ? "still running" : "already done");

  const WatchResult after = Watch(kAlice, job.id(), last_seq);
  const double resumed_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - killed_at).count();
  ASSERT_TRUE(after.status.ok()) << after.status.error_message();
  ASSERT_FALSE(after.events.empty());
  ExpectContiguous(after.events, last_seq + 1);
  ASSERT_EQ(FinalState(after), crater::v1::SUCCEEDED) << after.events.back().DebugString();
  int kinematics_after = 0;
  for (const auto& e : after.events) kinematics_after += e.has_kinematics() ? 1 : 0;
  EXPECT_GT(kinematics_after, 0) << "the solver kept streaming while no daemon ran";
  // Together: every event of the log once, in order.
  std::vector<JobEvent> all = before.events;
  all.insert(all.end(), after.events.begin(), after.events.end());
  ExpectContiguous(all, 1);
  EXPECT_EQ(all.size(), crater::read_event_log(JobDir(job.id()) / "events.log").size());

  // The scheduler of the new daemon notices that the adopted solver ended and settles the
  // store (read directly: GetJob and ListJobs show the log's terminal state before that).
  const auto terminal_seen = std::chrono::steady_clock::now();
  const bool settled = WaitUntilStored(job.id(), crater::v1::SUCCEEDED, std::chrono::seconds(10));
  EXPECT_TRUE(settled) << "the store still says the adopted job runs";
  const double settle_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - terminal_seen).count();
  Job done;
  ASSERT_TRUE(GetJob(kAlice, job.id(), &done).ok());
  EXPECT_EQ(done.state(), crater::v1::SUCCEEDED);
  EXPECT_EQ(done.last_seq(), all.back().seq());
  EXPECT_EQ(SolverProcesses(JobDir(job.id())), 0);
  if (launcher_ == "slurm") {
    EXPECT_EQ(SlurmJobOf(job.id()).state, "COMPLETED");
  }
  crater::v1::RunSummary summary;
  ASSERT_TRUE(Result(job.id(), &summary).ok());
  EXPECT_GT(summary.penetration_depth_m(), 0.0);
  const std::string bytes = Download(job.id());
  EXPECT_TRUE(bytes == ReadText(JobDir(job.id()) / "result.h5"))
      << "downloaded " << bytes.size() << " bytes";
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89HDF\r\n\x1a\n", 8));
  std::printf(
      "resumed after seq %llu: %zu more events (%d kinematics batches), SUCCEEDED %.1f s after the "
      "kill, "
      "settled in the store %.2f s after its last event\n",
      static_cast<unsigned long long>(last_seq), after.events.size(), kinematics_after,
      resumed_seconds, settle_seconds);

  // The restarted daemon also takes new work.
  Job next;
  ASSERT_TRUE(Submit(kAlice, FailingSpec(data_dir_), &next).ok());
  EXPECT_EQ(FinalState(Watch(kAlice, next.id(), 0)), crater::v1::FAILED);
  const int stopped = second.Kill(SIGTERM);
  EXPECT_TRUE(WIFEXITED(stopped) && WEXITSTATUS(stopped) == 0)
      << ReadText(data_dir_ / "craterd-2.out");
}

// 20 watchers and one stalled stream on one job: each of the 20 gets every event, in order,
// to the terminal state; the stalled one holds nobody up; the solver runs as fast as without
// watchers (figures printed and recorded; the assertion is deliberately loose).
TEST_F(ServiceFaultTest, TwentyWatchersAndAStalledOne) {
  StartDaemon();
  const std::string spec = TinySpec();

  // The same impact without watchers (this run also prepares the shared bed).
  Job alone;
  ASSERT_TRUE(Submit(kAlice, spec, &alone).ok());
  ASSERT_EQ(WaitUntilEnded(alone.id()).state(), crater::v1::SUCCEEDED);
  crater::v1::RunSummary unwatched;
  ASSERT_TRUE(Result(alone.id(), &unwatched).ok());

  Job job;
  ASSERT_TRUE(Submit(kAlice, spec, &job).ok());
  // The stalled watcher: reads one message, then nothing until the job is over. Its own
  // connection with a tiny flow-control window (no BDP growth), so that the daemon's writes
  // to it block after a few kilobytes instead of filling the client's buffers.
  grpc::ChannelArguments stalled_args;
  stalled_args.SetInt(GRPC_ARG_HTTP2_BDP_PROBE, 0);
  stalled_args.SetInt(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES, 1024);
  stalled_args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
  auto stalled_stub = ImpactService::NewStub(
      grpc::CreateCustomChannel("127.0.0.1:" + std::to_string(daemon_->port()),
                                grpc::InsecureChannelCredentials(), stalled_args));
  auto stalled_context = As(kAlice);
  crater::v1::WatchJobRequest stalled_request;
  stalled_request.set_job_id(job.id());
  auto stalled = stalled_stub->WatchJob(stalled_context.get(), stalled_request);
  crater::v1::WatchJobResponse first_message;
  ASSERT_TRUE(stalled->Read(&first_message));

  constexpr int kWatchers = 20;
  std::vector<WatchResult> results(kWatchers);
  std::vector<std::thread> watchers;
  for (int i = 0; i < kWatchers; ++i) {
    watchers.emplace_back(
        [&, i] { results[static_cast<std::size_t>(i)] = Watch(kAlice, job.id(), 0); });
  }
  for (auto& t : watchers) t.join();
  const Job done = WaitUntilEnded(job.id());
  ASSERT_EQ(done.state(), crater::v1::SUCCEEDED);

  const auto log = crater::read_event_log(JobDir(job.id()) / "events.log");
  const std::vector<std::uint64_t> expected = Seqs(log);
  for (int i = 0; i < kWatchers; ++i) {
    const WatchResult& w = results[static_cast<std::size_t>(i)];
    ASSERT_TRUE(w.status.ok()) << "watcher " << i << ": " << w.status.error_message();
    ExpectContiguous(w.events, 1);
    EXPECT_EQ(Seqs(w.events), expected) << "watcher " << i;
    EXPECT_EQ(FinalState(w), crater::v1::SUCCEEDED) << "watcher " << i;
  }
  EXPECT_TRUE(Serving()) << "the stalled stream holds nothing up";
  // The stalled watcher reads again: its stream kept its place and delivers the rest.
  std::vector<JobEvent> late;
  if (first_message.has_event()) late.push_back(first_message.event());
  crater::v1::WatchJobResponse response;
  while (stalled->Read(&response)) {
    if (response.has_event()) late.push_back(response.event());
  }
  EXPECT_TRUE(stalled->Finish().ok());
  EXPECT_EQ(Seqs(late), expected) << "the stalled watcher, once it reads again";
  const auto log_bytes = fs::file_size(JobDir(job.id()) / "events.log");

  crater::v1::RunSummary watched;
  ASSERT_TRUE(Result(job.id(), &watched).ok());
  const double ratio = unwatched.particle_steps_per_second() / watched.particle_steps_per_second();
  RecordProperty("unwatched_particle_steps_per_second",
                 std::to_string(unwatched.particle_steps_per_second()));
  RecordProperty("watched_particle_steps_per_second",
                 std::to_string(watched.particle_steps_per_second()));
  RecordProperty("unwatched_wall_seconds", std::to_string(unwatched.wall_seconds()));
  RecordProperty("watched_wall_seconds", std::to_string(watched.wall_seconds()));
  RecordProperty("slowdown_ratio", std::to_string(ratio));
  std::printf(
      "%zu events (%ju bytes) to each of %d watchers (+1 stalled); impact phase: unwatched %.3g "
      "particle-steps/s "
      "in %.2f s, watched %.3g particle-steps/s in %.2f s, slowdown %.3f\n",
      expected.size(), static_cast<std::uintmax_t>(log_bytes), kWatchers,
      unwatched.particle_steps_per_second(), unwatched.wall_seconds(),
      watched.particle_steps_per_second(), watched.wall_seconds(), ratio);
  EXPECT_LT(ratio, 2.0) << "timing on a shared machine is noisy; only a gross slowdown fails";
}

// Two impacts that differ only in the drop height share one bed spec. With room for both at
// once, the second waits QUEUED while the first prepares the bed, then loads it.
TEST_F(ServiceFaultTest, SameBedSpecIsPreparedOnce) {
  StartDaemon(/*ranks=*/1, /*concurrent=*/2);
  Job high, low;
  ASSERT_TRUE(
      Submit(kAlice, TinySpec([](auto& s) { s.mutable_projectile()->set_drop_height(0.1); }), &high)
          .ok());
  ASSERT_TRUE(
      Submit(kAlice, TinySpec([](auto& s) { s.mutable_projectile()->set_drop_height(0.05); }), &low)
          .ok());
  ASSERT_FALSE(high.bed_hash().empty());
  EXPECT_EQ(high.bed_hash(), low.bed_hash());
  const fs::path bed = crater::cached_bed_file(data_dir_ / "beds", high.bed_hash());

  // While the bed file is missing, the second job stays QUEUED.
  bool low_waited = false;
  bool low_started_early = false;
  while (!fs::exists(bed)) {
    Job h, l;
    ASSERT_TRUE(GetJob(kAlice, high.id(), &h).ok());
    ASSERT_TRUE(GetJob(kAlice, low.id(), &l).ok());
    ASSERT_FALSE(Ended(h.state())) << h.reason();
    if (fs::exists(bed)) break;  // the scheduler may have started it since
    if (l.state() != crater::v1::QUEUED) {
      low_started_early = true;
      break;
    }
    low_waited = low_waited || h.state() == crater::v1::RUNNING;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  EXPECT_FALSE(low_started_early) << "the second job started while its bed was being prepared";
  EXPECT_TRUE(low_waited) << "the second job waited QUEUED while the first prepared the bed";
  const Job high_done = WaitUntilEnded(high.id());
  const Job low_done = WaitUntilEnded(low.id());
  ASSERT_EQ(high_done.state(), crater::v1::SUCCEEDED) << high_done.reason();
  ASSERT_EQ(low_done.state(), crater::v1::SUCCEEDED) << low_done.reason();

  const std::string high_log = ReadText(JobDir(high.id()) / "solver.log");
  const std::string low_log = ReadText(JobDir(low.id()) / "solver.log");
  EXPECT_NE(high_log.find("bed prepared"), std::string::npos) << high_log;
  EXPECT_EQ(low_log.find("bed prepared"), std::string::npos) << low_log;
  EXPECT_NE(low_log.find("reusing the prepared bed"), std::string::npos) << low_log;
  int beds = 0;
  for (const auto& entry : fs::directory_iterator(data_dir_ / "beds"))
    beds += entry.path().extension() == ".h5";
  EXPECT_EQ(beds, 1);
  crater::v1::RunSummary high_summary, low_summary;
  ASSERT_TRUE(Result(high.id(), &high_summary).ok());
  ASSERT_TRUE(Result(low.id(), &low_summary).ok());
  EXPECT_EQ(high_summary.grains(), low_summary.grains()) << "one bed";
  EXPECT_DOUBLE_EQ(high_summary.bed_height_m(), low_summary.bed_height_m());
  EXPECT_GT(high_summary.impact_speed_m_s(), low_summary.impact_speed_m_s());
  // Overlap of the two impact phases (informational: the rule waits only for the bed).
  const bool overlapped = low_done.start_time().seconds() < high_done.finish_time().seconds();
  std::printf("bed %s prepared once (%.1f s); the second impact started %s the first ended\n",
              high.bed_hash().c_str(), high_summary.preparation_wall_seconds(),
              overlapped ? "before" : "after");
}

}  // namespace
