// What an independent client found in WatchJob and ListJobs (issue 12): an after_seq past the
// log streamed heartbeats claiming it, ListJobs(state) filtered on the store while returning
// the log's state, and each replay held the whole event log in memory.
#include <signal.h>

#include <atomic>
#include <iostream>
#include <limits>
#include <numeric>

#include "crater/spec/event_log.hpp"
#include "daemon_process.hpp"
#include "service_test_support.hpp"

namespace {

using namespace service_test;

class WatchBoundsTest : public ServiceTest {
 protected:
  // A tiny job whose solver is frozen (SIGSTOP) while it runs: whatever the test appends to its
  // log then is the log's end, with the scheduler not yet settling anything.
  Job FrozenRunningJob() {
    Job job;
    EXPECT_TRUE(Submit(kAlice, TinySpec(), &job).ok());
    const WatchResult started =
        Watch(kAlice, job.id(), 0, [](const JobEvent& e) { return e.has_progress(); });
    EXPECT_FALSE(started.events.empty());
    EXPECT_TRUE(!started.events.empty() && started.events.back().has_progress())
        << "the solver is running";
    EXPECT_GE(KillSolver(JobDir(job.id()), SIGSTOP), 1);
    return job;
  }

  void TearDown() override {
    for (int i = 0; i < 50 && SolverProcesses(data_dir_ / "jobs") > 0; ++i) {
      KillSolver(data_dir_ / "jobs", SIGKILL);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    ServiceTest::TearDown();
  }

  // Signals every process whose command line names the directory; returns how many.
  static int KillSolver(const fs::path& dir, int signal) {
    int count = 0;
    for (const auto& entry : fs::directory_iterator("/proc")) {
      const std::string name = entry.path().filename().string();
      if (name.find_first_not_of("0123456789") != std::string::npos) continue;
      if (ReadText(entry.path() / "cmdline").find(dir.string()) == std::string::npos) continue;
      count += ::kill(static_cast<pid_t>(std::stol(name)), signal) == 0 ? 1 : 0;
    }
    return count;
  }

  // A job cancelled while queued: it has ended, and its log is QUEUED, CANCELLED.
  Job CancelledJob() {
    Job job;
    EXPECT_TRUE(Submit(kAlice, TinySpec(), &job).ok());
    Job cancelled;
    EXPECT_TRUE(Cancel(kAlice, job.id(), &cancelled).ok());
    for (int i = 0; i < 100 && FinalState(Watch(kAlice, job.id(), 0)) != crater::v1::CANCELLED;
         ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return job;
  }

  // A replay that keeps only each event's seq and the final state (not 105 MB per watcher).
  struct Replay {
    grpc::Status status;
    std::vector<std::uint64_t> seqs;
    crater::v1::JobState final_state = crater::v1::JOB_STATE_UNSPECIFIED;
  };
  Replay ReplaySeqs(const std::string& id) {
    auto context = As(kAlice);
    crater::v1::WatchJobRequest request;
    request.set_job_id(id);
    auto reader = stub_->WatchJob(context.get(), request);
    Replay replay;
    crater::v1::WatchJobResponse response;
    while (reader->Read(&response)) {
      if (!response.has_event()) continue;
      replay.seqs.push_back(response.event().seq());
      if (response.event().has_state()) replay.final_state = response.event().state().state();
    }
    replay.status = reader->Finish();
    return replay;
  }

  std::vector<Job> Listed(crater::v1::JobState state) {
    crater::v1::ListJobsRequest request;
    request.set_state(state);
    crater::v1::ListJobsResponse listed;
    EXPECT_TRUE(stub_->ListJobs(As(kAlice).get(), request, &listed).ok());
    return {listed.jobs().begin(), listed.jobs().end()};
  }
};

// As DownloadResult does for an offset past the end; at the newest seq the stream just ends.
TEST_F(WatchBoundsTest, AnAfterSeqPastTheLogIsOutOfRange) {
  StartDaemon();
  const Job job = CancelledJob();
  const WatchResult all = Watch(kAlice, job.id(), 0);
  ASSERT_EQ(FinalState(all), crater::v1::CANCELLED);
  const std::uint64_t newest = all.events.back().seq();
  for (const std::uint64_t after :
       {newest + 1, std::uint64_t{1'000'000'000}, std::numeric_limits<std::uint64_t>::max()}) {
    const WatchResult past = Watch(kAlice, job.id(), after);
    EXPECT_EQ(past.status.error_code(), StatusCode::OUT_OF_RANGE)
        << after << ": " << past.status.error_message();
    EXPECT_EQ(past.status.error_message().rfind("after_seq: ", 0), 0u)
        << past.status.error_message();
    EXPECT_EQ(past.heartbeats, 0);
  }
  const WatchResult at_end = Watch(kAlice, job.id(), newest);
  EXPECT_TRUE(at_end.status.ok()) << at_end.status.error_message();
  EXPECT_TRUE(at_end.events.empty());
}

// The solver's terminal event is in the log before the scheduler settles the store. Frozen
// (SIGSTOP) right there, the job must be listed under the state it is returned with.
TEST_F(WatchBoundsTest, ListJobsFiltersOnTheStateItReturns) {
  StartDaemon();
  const Job job = FrozenRunningJob();
  crater::append_event(JobDir(job.id()) / "events.log",
                       crater::state_event(crater::v1::FAILED, "frozen by the test"));

  Job shown;
  ASSERT_TRUE(GetJob(kAlice, job.id(), &shown).ok());
  EXPECT_EQ(shown.state(), crater::v1::FAILED);
  const auto failed = Listed(crater::v1::FAILED);
  ASSERT_EQ(failed.size(), 1u) << "listed under the state GetJob shows";
  EXPECT_EQ(failed[0].state(), crater::v1::FAILED);
  for (const Job& j : Listed(crater::v1::RUNNING)) {
    EXPECT_NE(j.id(), job.id()) << "listed as RUNNING but returned "
                                << crater::v1::JobState_Name(j.state());
  }
  KillSolver(JobDir(job.id()), SIGKILL);
}

// The same window for a SUCCEEDED end: GetJob and ListJobs show it from the log with the
// result's checksum the log carries (a client that sees SUCCEEDED checks its download against
// it; found by the 30-minute soak, where two downloads met an empty checksum).
TEST_F(WatchBoundsTest, ASucceededJobShownFromItsLogCarriesItsChecksum) {
  StartDaemon();
  const Job job = FrozenRunningJob();
  const std::string checksum(64, 'a');
  crater::EventLogWriter(JobDir(job.id()) / "events.log").succeeded_with_result(checksum);

  Job shown;
  ASSERT_TRUE(GetJob(kAlice, job.id(), &shown).ok());
  EXPECT_EQ(shown.state(), crater::v1::SUCCEEDED);
  EXPECT_EQ(shown.result_sha256(), checksum);
  const auto listed = Listed(crater::v1::SUCCEEDED);
  ASSERT_EQ(listed.size(), 1u);
  EXPECT_EQ(listed[0].result_sha256(), checksum);
  KillSolver(JobDir(job.id()), SIGKILL);
}

// 20 replays at once of a 105 MB log (105 temperature slices of 1 MiB) by a separate craterd:
// its peak resident memory grows by far less than one copy of the log (each replay reads one
// 1 MiB chunk at a time), and every watcher gets every event once.
TEST_F(WatchBoundsTest, TwentyReplaysOfALargeLogStayInBoundedMemory) {
  constexpr int kSlices = 105, kWatchers = 20;
  constexpr long kBoundKb = 200 * 1024;  // 20 streams x (a chunk + gRPC's buffers), generously
  StartDaemon();
  const Job job = CancelledJob();
  StopDaemon();
  const fs::path log = JobDir(job.id()) / "events.log";
  fs::remove(log);
  {
    crater::EventLogWriter writer(log);
    writer.state(crater::v1::QUEUED);
    crater::v1::JobEvent slice;
    slice.mutable_temperature()->set_nx(512);
    slice.mutable_temperature()->set_ny(256);
    slice.mutable_temperature()->mutable_theta_m2_s2()->Resize(512 * 256, 1e-3);
    for (int i = 0; i < kSlices; ++i) writer.append(slice);
    writer.state(crater::v1::CANCELLED, "cancelled by alice");
  }
  ASSERT_GT(fs::file_size(log), 100u << 20);
  {
    std::ofstream file(data_dir_ / "craterd.conf");
    file << ConfigText();
  }
  DaemonProcess daemon(data_dir_ / "craterd.conf", data_dir_ / "craterd.out");
  const int port = daemon.WaitForPort();
  ASSERT_GT(port, 0) << ReadText(data_dir_ / "craterd.out");
  Connect(port);
  Job warm;
  ASSERT_TRUE(GetJob(kAlice, job.id(), &warm).ok());
  const long before_kb = ProcessMemoryKb(daemon.pid(), "VmRSS");

  std::vector<std::future<Replay>> watchers;
  for (int i = 0; i < kWatchers; ++i) {
    watchers.push_back(std::async(std::launch::async, [&] { return ReplaySeqs(job.id()); }));
  }
  std::vector<std::uint64_t> expected(kSlices + 2);
  std::iota(expected.begin(), expected.end(), std::uint64_t{1});
  for (auto& w : watchers) {
    const Replay replay = w.get();
    ASSERT_TRUE(replay.status.ok()) << replay.status.error_message();
    EXPECT_EQ(replay.seqs, expected) << "every event once, in order";
    EXPECT_EQ(replay.final_state, crater::v1::CANCELLED);
  }
  const long peak_kb = ProcessMemoryKb(daemon.pid(), "VmHWM");
  const long after_kb = ProcessMemoryKb(daemon.pid(), "VmRSS");
  std::cout << "craterd RSS before " << before_kb / 1024 << " MB, peak " << peak_kb / 1024
            << " MB, after " << after_kb / 1024 << " MB for " << kWatchers << " replays of "
            << (fs::file_size(log) >> 20) << " MB\n";
  RecordProperty("rss_growth_kb", std::to_string(peak_kb - before_kb));
  EXPECT_LT(peak_kb - before_kb, kBoundKb);
}

}  // namespace
