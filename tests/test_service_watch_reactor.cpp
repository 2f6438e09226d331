// WatchJob and WatchStudy on gRPC's callback API (issue 31): 300 watchers of one job on a few
// daemon threads; watchers cancelled mid-stream (stalled ones among them, a write in flight)
// end on the daemon and leave the others be; a shutdown with watchers attached ends every one
// and returns. The watched job is frozen (SIGSTOP) once its solver runs, so it stays RUNNING as
// long as a test needs, and the test appends what a solver would write. Timing is never
// checked: the waits below are guards against a hang.
#include <grpcpp/support/client_callback.h>
#include <signal.h>

#include <condition_variable>
#include <mutex>
#include <regex>

#include "crater/v1/study.grpc.pb.h"
#include "daemon_process.hpp"
#include "service_test_support.hpp"

// After Eigen (through the support header): httplib brings <resolv.h>, whose _res macro breaks
// Eigen's parameters of that name.
#include <httplib.h>

namespace {

using namespace service_test;
using crater::v1::WatchJobResponse;
using crater::v1::WatchStudyResponse;

constexpr auto kGuard = std::chrono::seconds(120);  // a hang, not a slow machine

// One watch on the client's callback API, so that hundreds of them need no threads here. With
// stall_after > 0 it stops reading after that many messages until Resume.
template <class Response>
class AsyncWatch final : public grpc::ClientReadReactor<Response> {
 public:
  // start(context, reactor) calls the stub's async() method with the request.
  template <class StartCall>
  AsyncWatch(const char* token, StartCall start, int stall_after = 0) : stall_after_(stall_after) {
    context_.AddMetadata("authorization", std::string("Bearer ") + token);
    context_.set_deadline(std::chrono::system_clock::now() + std::chrono::minutes(10));
    start(&context_, this);
    this->StartRead(&response_);
    this->StartCall();
  }

  // gRPC must not call a reactor that is gone: end the call first (a no-op once it has ended).
  ~AsyncWatch() override {
    Cancel();
    Await();
  }

  void OnReadDone(bool ok) override {
    if (!ok) return;  // OnDone follows
    bool stall = false;
    {
      std::lock_guard lock(mutex_);
      if (response_.has_event()) {
        seqs_.push_back(response_.event().seq());
        if (response_.event().has_state()) last_state_ = response_.event().state().state();
      }
      stall = stall_after_ > 0 && ++messages_ == stall_after_;
    }
    changed_.notify_all();
    if (!stall) this->StartRead(&response_);
  }
  void OnDone(const grpc::Status& status) override {
    {
      std::lock_guard lock(mutex_);
      status_ = status;
      done_ = true;
    }
    changed_.notify_all();
  }

  void Resume() { this->StartRead(&response_); }
  void Cancel() { context_.TryCancel(); }
  bool WaitForEvents(std::size_t count) {
    std::unique_lock lock(mutex_);
    return changed_.wait_for(lock, kGuard, [&] { return seqs_.size() >= count || done_; }) &&
           seqs_.size() >= count;
  }
  // Its final status; DEADLINE_EXCEEDED here when it did not end within the guard.
  grpc::Status Await() {
    std::unique_lock lock(mutex_);
    if (!changed_.wait_for(lock, kGuard, [&] { return done_; }))
      return grpc::Status(StatusCode::DEADLINE_EXCEEDED, "still open");
    return status_;
  }
  std::vector<std::uint64_t> seqs() {
    std::lock_guard lock(mutex_);
    return seqs_;
  }
  crater::v1::JobState last_state() {
    std::lock_guard lock(mutex_);
    return last_state_;
  }

 private:
  grpc::ClientContext context_;
  Response response_;
  const int stall_after_;
  std::mutex mutex_;
  std::condition_variable changed_;
  int messages_ = 0;
  std::vector<std::uint64_t> seqs_;
  crater::v1::JobState last_state_ = crater::v1::JOB_STATE_UNSPECIFIED;
  grpc::Status status_;
  bool done_ = false;
};
using JobWatcher = AsyncWatch<WatchJobResponse>;

std::vector<std::uint64_t> OneTo(std::uint64_t last) {
  std::vector<std::uint64_t> seqs(last);
  for (std::uint64_t i = 0; i < last; ++i) seqs[i] = i + 1;
  return seqs;
}

// A number of /proc/PID/status ("Threads", "VmRSS" in kB); ProcessMemoryKb reads any of them.
long StatusNumber(pid_t pid, const std::string& field) { return ProcessMemoryKb(pid, field); }

class WatchReactorTest : public ServiceTest {
 protected:
  void TearDown() override {
    daemon_.reset();
    process_.reset();
    KillSolversUnder(data_dir_ / "jobs");
    ServiceTest::TearDown();
  }

  // A job whose solver has started and is stopped there: RUNNING until the test ends it.
  Job FrozenRunningJob() {
    Job job;
    EXPECT_TRUE(Submit(kAlice, TinySpec(), &job).ok());
    Watch(kAlice, job.id(), 0, [](const JobEvent& e) {
      return e.has_state() && e.state().state() == crater::v1::RUNNING;
    });
    for (int i = 0; i < 300 && SolverProcesses(JobDir(job.id())) == 0; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    EXPECT_GT(SignalSolver(job.id(), SIGSTOP), 0) << "the solver runs";
    return job;
  }

  int SignalSolver(const std::string& id, int signal) {
    int count = 0;
    for (const auto& entry : fs::directory_iterator("/proc")) {
      const std::string name = entry.path().filename().string();
      if (name.find_first_not_of("0123456789") != std::string::npos) continue;
      if (ReadText(entry.path() / "cmdline").find(JobDir(id).string()) == std::string::npos)
        continue;
      count += ::kill(static_cast<pid_t>(std::stol(name)), signal) == 0 ? 1 : 0;
    }
    return count;
  }

  std::uint64_t LastSeq(const std::string& id) {
    const auto last = crater::last_event(JobDir(id) / "events.log");
    return last ? last->seq() : 0;
  }

  // What a solver would append: temperature slices of about `bytes` each.
  void AppendSlices(const std::string& id, int count, int bytes) {
    crater::EventLogWriter writer(JobDir(id) / "events.log");
    crater::v1::JobEvent slice;
    slice.mutable_temperature()->set_nx(bytes / 8);
    slice.mutable_temperature()->set_ny(1);
    slice.mutable_temperature()->mutable_theta_m2_s2()->Resize(bytes / 8, 1e-3);
    for (int i = 0; i < count; ++i) writer.append(slice);
  }

  std::unique_ptr<JobWatcher> WatchAsync(const std::string& id, ImpactService::Stub& stub,
                                         int stall_after = 0) {
    crater::v1::WatchJobRequest request;
    request.set_job_id(id);
    return std::make_unique<JobWatcher>(
        kAlice,
        [&stub, request](grpc::ClientContext* context, JobWatcher* watcher) {
          stub.async()->WatchJob(context, &request, watcher);
        },
        stall_after);
  }

  // A channel with flow-control windows so small that the daemon's writes to a watcher that
  // does not read block at once (as in LoadTest).
  std::unique_ptr<ImpactService::Stub> TinyWindowStub(int port) {
    grpc::ChannelArguments args;
    args.SetInt(GRPC_ARG_HTTP2_BDP_PROBE, 0);
    args.SetInt(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES, 1024);
    args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
    return ImpactService::NewStub(grpc::CreateCustomChannel(
        "127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials(), args));
  }

  // crater_watchers from the dashboard's /metrics: the WatchJob streams open on the daemon.
  int OpenStreams() {
    httplib::Client web("127.0.0.1", daemon_->dashboard_port());
    const auto page = web.Get("/metrics");
    std::smatch m;
    static const std::regex line("\ncrater_watchers (\\d+)");
    if (!page || !std::regex_search(page->body, m, line)) return -1;
    return std::stoi(m[1]);
  }
  bool WaitForOpenStreams(int count) {
    const auto give_up = std::chrono::steady_clock::now() + kGuard;
    while (OpenStreams() != count && std::chrono::steady_clock::now() < give_up)
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    return OpenStreams() == count;
  }

  std::unique_ptr<DaemonProcess> process_;
};

// 300 watchers of one job, through one connection, cost the daemon no thread each: the synchronous
// API held one gRPC thread per open stream (300 more; 1 015 threads with 1 000, docs/
// performance.md). The bound is counted from the threads with one watcher, which already include
// craterd's own (main, scheduler, relay, study monitor, the watch pool's 2) and gRPC's (pollers,
// event engine, timers, executors: 17 in all here, as many with 300). Its 40 leave room for what
// gRPC may add under load (its event engine may grow its pool when busy, pollers up to 2 per
// queue, a thread per unary call in flight) and are still a small fraction of one per watcher.
TEST_F(WatchReactorTest, ThreeHundredWatchersShareAFewThreads) {
  constexpr int kWatchers = 300, kThreadAllowance = 40;
  std::ofstream(data_dir_ / "craterd.conf") << ConfigText();
  process_ = std::make_unique<DaemonProcess>(data_dir_ / "craterd.conf", data_dir_ / "craterd.out");
  const int port = process_->WaitForPort();
  ASSERT_GT(port, 0) << ReadText(data_dir_ / "craterd.out");
  Connect(port);
  const Job job = FrozenRunningJob();
  const std::uint64_t last = LastSeq(job.id());

  std::vector<std::unique_ptr<JobWatcher>> watchers;
  watchers.push_back(WatchAsync(job.id(), *stub_));
  ASSERT_TRUE(watchers.back()->WaitForEvents(last));
  const long one_watcher = StatusNumber(process_->pid(), "Threads");
  while (static_cast<int>(watchers.size()) < kWatchers)
    watchers.push_back(WatchAsync(job.id(), *stub_));
  for (auto& w : watchers) ASSERT_TRUE(w->WaitForEvents(last)) << "every watcher has the log";
  long most = 0;
  for (int i = 0; i < 20; ++i) {  // across heartbeats (one a second, to each watcher)
    most = std::max(most, StatusNumber(process_->pid(), "Threads"));
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
  }
  const long rss_kb = StatusNumber(process_->pid(), "VmRSS");
  std::printf("craterd: %ld threads with 1 watcher, at most %ld with %d; RSS %ld MB\n", one_watcher,
              most, kWatchers, rss_kb / 1024);
  RecordProperty("threads_one_watcher", std::to_string(one_watcher));
  RecordProperty("threads_300_watchers", std::to_string(most));
  EXPECT_LE(most, one_watcher + kThreadAllowance);

  Job cancelled;
  ASSERT_TRUE(Cancel(kAlice, job.id(), &cancelled).ok());
  for (auto& w : watchers) {
    const grpc::Status s = w->Await();
    ASSERT_TRUE(s.ok()) << s.error_message();
    EXPECT_EQ(w->last_state(), crater::v1::CANCELLED);
    EXPECT_EQ(w->seqs(), OneTo(LastSeq(job.id()))) << "every event once, in order";
  }
}

// Cancelled mid-stream, a watcher's stream ends on the daemon (its open-stream count falls),
// stalled ones with a write in flight too; the others get every event to the job's end.
TEST_F(WatchReactorTest, WatchersCancelledMidStreamEndAndTheOthersGoOn) {
  config_extra_ = "dashboard { listen_address: \"127.0.0.1:0\" }\n";
  StartDaemon();
  const Job job = FrozenRunningJob();
  ASSERT_TRUE(WaitForOpenStreams(0));
  const auto tiny_window = TinyWindowStub(daemon_->port());
  std::vector<std::unique_ptr<JobWatcher>> readers, stalled;
  for (int i = 0; i < 10; ++i) readers.push_back(WatchAsync(job.id(), *stub_));
  for (int i = 0; i < 2; ++i) stalled.push_back(WatchAsync(job.id(), *tiny_window, 1));
  for (auto& w : readers) ASSERT_TRUE(w->WaitForEvents(LastSeq(job.id())));
  for (auto& w : stalled) ASSERT_TRUE(w->WaitForEvents(1));
  ASSERT_TRUE(WaitForOpenStreams(12));

  AppendSlices(job.id(), 4, 256 << 10);  // a megabyte the stalled ones cannot take
  for (auto& w : readers) ASSERT_TRUE(w->WaitForEvents(LastSeq(job.id())));
  for (int i = 0; i < 5; ++i) readers[static_cast<std::size_t>(i)]->Cancel();
  for (auto& w : stalled) w->Cancel();
  for (int i = 0; i < 5; ++i)
    EXPECT_EQ(readers[static_cast<std::size_t>(i)]->Await().error_code(), StatusCode::CANCELLED);
  for (auto& w : stalled) EXPECT_EQ(w->Await().error_code(), StatusCode::CANCELLED);
  EXPECT_TRUE(WaitForOpenStreams(5)) << OpenStreams() << " open: the cancelled ones ended";

  Job cancelled;
  ASSERT_TRUE(Cancel(kAlice, job.id(), &cancelled).ok());
  for (int i = 5; i < 10; ++i) {
    JobWatcher& w = *readers[static_cast<std::size_t>(i)];
    const grpc::Status s = w.Await();
    ASSERT_TRUE(s.ok()) << s.error_message();
    EXPECT_EQ(w.last_state(), crater::v1::CANCELLED);
    EXPECT_EQ(w.seqs(), OneTo(LastSeq(job.id()))) << "every event once, in order";
  }
  EXPECT_TRUE(WaitForOpenStreams(0));
  EXPECT_TRUE(Serving());
}

// A shutdown with job and study watchers attached (stalled ones among them) returns, and ends
// every watch: UNAVAILABLE with the message clients resume on, as with the synchronous API.
TEST_F(WatchReactorTest, ShutdownWithWatchersAttachedEndsThemAll) {
  StartDaemon();
  const Job job = FrozenRunningJob();
  auto studies = crater::v1::StudyService::NewStub(channel_);
  crater::v1::SubmitStudyRequest submit;
  const auto parsed = google::protobuf::util::JsonStringToMessage(
      "{\"name\": \"queued behind the frozen job\", \"base\": " + TinySpec() +
          ", \"axes\": [{\"path\": \"projectile.drop_height\", \"values\": [0.04]}]}",
      submit.mutable_study());
  ASSERT_TRUE(parsed.ok()) << parsed.ToString();
  crater::v1::Study study;
  ASSERT_TRUE(studies->SubmitStudy(As(kAlice).get(), submit, &study).ok());

  const auto tiny_window = TinyWindowStub(daemon_->port());
  std::vector<std::unique_ptr<JobWatcher>> readers, stalled;
  for (int i = 0; i < 50; ++i) readers.push_back(WatchAsync(job.id(), *stub_));
  for (int i = 0; i < 2; ++i) stalled.push_back(WatchAsync(job.id(), *tiny_window, 1));
  crater::v1::WatchStudyRequest watch_study;
  watch_study.set_study_id(study.id());
  AsyncWatch<WatchStudyResponse> study_watcher(
      kAlice, [&](grpc::ClientContext* context, AsyncWatch<WatchStudyResponse>* watcher) {
        studies->async()->WatchStudy(context, &watch_study, watcher);
      });
  ASSERT_TRUE(study_watcher.WaitForEvents(1));
  for (auto& w : stalled) ASSERT_TRUE(w->WaitForEvents(1));
  AppendSlices(job.id(), 4, 256 << 10);
  for (auto& w : readers) ASSERT_TRUE(w->WaitForEvents(LastSeq(job.id())));

  auto stopped = std::async(std::launch::async, [&] { daemon_->Shutdown(); });
  ASSERT_EQ(stopped.wait_for(kGuard), std::future_status::ready) << "Shutdown returns";
  const auto expect_resumable = [](const grpc::Status& s) {
    EXPECT_EQ(s.error_code(), StatusCode::UNAVAILABLE) << s.error_message();
    EXPECT_EQ(s.error_message(), "craterd is shutting down; resume with after_seq");
  };
  for (auto& w : readers) expect_resumable(w->Await());
  expect_resumable(study_watcher.Await());
  for (auto& w : stalled) {
    w->Resume();                        // its status comes after the messages it left unread
    const grpc::Status s = w->Await();  // cut off at the grace's end: not OK, whichever code
    EXPECT_FALSE(s.ok());
    EXPECT_NE(s.error_code(), StatusCode::DEADLINE_EXCEEDED) << "it ended";
  }
}

}  // namespace
