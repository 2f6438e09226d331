// craterd under load (issue 32), against a real daemon on loopback with real crater-solve runs:
// hundreds of queued jobs and a study across a SIGKILL of the daemon and its restart, every job
// run exactly once, each owner's jobs started in their order with the fair share between owners
// kept, every result's checksum equal to the store's; and 100 watchers of one job with 10
// stalled ones. The jobs are the cheapest impact the service admits on tiny's bed (0.5 ms of
// impact, a few tens of steps: a solver start, a bed load and the result's writing).
//
// Sizes (CTest label "load"): CRATER_LOAD_JOBS single jobs (default 200, half alice's, half
// bob's) and a study of CRATER_LOAD_STUDY_MEMBERS members (default 40; 100 by hand), and
// CRATER_LOAD_WATCHERS watchers (default 100).
#include <signal.h>

#include <algorithm>
#include <map>
#include <set>

#include "crater/files/file_sha256.hpp"
#include "crater/v1/study.grpc.pb.h"
#include "daemon_process.hpp"
#include "service_test_support.hpp"

namespace {

using namespace service_test;

int EnvInt(const char* name, int fallback) {
  const char* text = std::getenv(name);
  return text && *text ? std::atoi(text) : fallback;
}

bool Ended(crater::v1::JobState s) {
  return s == crater::v1::SUCCEEDED || s == crater::v1::FAILED || s == crater::v1::CANCELLED;
}

// The cheapest admissible impact: tiny's bed, 0.5 ms of impact.
std::string NoOpSpec(double drop_height = 0.05) {
  return TinySpec([drop_height](crater::v1::SceneSpec& s) {
    s.mutable_stop()->set_max_time(5e-4);
    s.mutable_stop()->set_rest_duration(2e-4);
    s.mutable_projectile()->set_drop_height(drop_height);
  });
}

std::int64_t Nanos(const google::protobuf::Timestamp& t) {
  return t.seconds() * 1'000'000'000 + t.nanos();
}

class LoadTest : public ServiceTest {
 protected:
  void SetUp() override {
    ServiceTest::SetUp();
    // Room for everything at once: the per-user limits would refuse the 101st job.
    config_extra_ =
        "default_max_active_jobs: 1000\ndefault_max_submissions_per_minute: 5000\n"
        "default_max_study_members: 500\n";
  }

  void TearDown() override {
    daemon_.reset();
    process_.reset();
    KillSolversUnder(data_dir_ / "jobs");
    ServiceTest::TearDown();
  }

  void StartProcess(const std::string& log_name) {
    const fs::path config = data_dir_ / "craterd.conf";
    if (!fs::exists(config)) std::ofstream(config) << ConfigText(1, 2);
    process_ = std::make_unique<DaemonProcess>(config, data_dir_ / log_name);
    port_ = process_->WaitForPort();
    ASSERT_GT(port_, 0) << ReadText(data_dir_ / log_name);
    Connect(port_);
    studies_ = crater::v1::StudyService::NewStub(channel_);
  }

  // Every job of every owner, from the admin's ListJobs, page by page.
  std::vector<Job> AllJobs() {
    std::vector<Job> all;
    crater::v1::ListJobsRequest request;
    request.set_page_size(500);
    do {
      crater::v1::ListJobsResponse page;
      const grpc::Status s = stub_->ListJobs(As(kAdmin).get(), request, &page);
      EXPECT_TRUE(s.ok()) << s.error_message();
      if (!s.ok()) break;
      all.insert(all.end(), page.jobs().begin(), page.jobs().end());
      request.set_page_token(page.next_page_token());
    } while (!request.page_token().empty());
    return all;
  }

  int CountEnded() {
    int ended = 0;
    for (const Job& j : AllJobs()) ended += Ended(j.state()) ? 1 : 0;
    return ended;
  }

  // Polls until `done` or the timeout; returns whether done.
  bool WaitFor(const std::function<bool()>& done, std::chrono::minutes timeout) {
    const auto give_up = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < give_up) {
      if (done()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
    return done();
  }

  crater::v1::Study GetStudy(const std::string& id) {
    crater::v1::GetStudyRequest request;
    request.set_study_id(id);
    crater::v1::Study study;
    EXPECT_TRUE(studies_->GetStudy(As(kAlice).get(), request, &study).ok());
    return study;
  }

  // One job's log read whole: seqs 1, 2, ... with one QUEUED, one RUNNING of the impact phase,
  // one summary and one terminal event (its last): the job ran once.
  void ExpectRanOnce(const Job& job) {
    std::vector<JobEvent> log;
    try {
      log = crater::read_event_log(JobDir(job.id()) / "events.log");
    } catch (const std::exception& e) {
      ADD_FAILURE() << job.id() << ": " << e.what();
      return;
    }
    ExpectContiguous(log, 1);
    int queued = 0, impact = 0, summaries = 0, terminal = 0;
    for (const auto& e : log) {
      queued += e.has_state() && e.state().state() == crater::v1::QUEUED;
      impact += e.has_state() && e.state().state() == crater::v1::RUNNING &&
                e.state().phase() == "impact";
      summaries += e.has_summary();
      terminal += crater::is_terminal(e);
    }
    EXPECT_EQ(queued, 1) << job.id();
    EXPECT_EQ(impact, 1) << job.id() << " ran " << impact << " times";
    EXPECT_EQ(summaries, 1) << job.id();
    EXPECT_EQ(terminal, 1) << job.id();
    ASSERT_FALSE(log.empty());
    EXPECT_EQ(log.back().seq(), job.last_seq()) << job.id() << ": the store's last seq";
  }

  std::unique_ptr<DaemonProcess> process_;
  int port_ = 0;
  std::unique_ptr<crater::v1::StudyService::Stub> studies_;
};

// Submitted while the first job prepares the bed they all share (so they all wait queued),
// then the daemon is killed with SIGKILL a third of the way through and started again.
TEST_F(LoadTest, HundredsOfQueuedJobsAndAStudyAcrossASigkillEachRunOnceInOrder) {
  const int jobs = EnvInt("CRATER_LOAD_JOBS", 200);
  const int members = EnvInt("CRATER_LOAD_STUDY_MEMBERS", 40);
  StartProcess("craterd-1.log");
  Job bed_job;
  ASSERT_TRUE(Submit(kAlice, NoOpSpec(), &bed_job).ok());

  std::map<std::string, std::vector<std::string>> submitted;  // owner -> ids, in order
  submitted["alice"].push_back(bed_job.id());
  const auto submit_started = std::chrono::steady_clock::now();
  for (int i = 0; i < jobs; ++i) {
    const bool alice = i < jobs / 2;
    Job job;
    const grpc::Status s = Submit(alice ? kAlice : kBob, NoOpSpec(0.02 + 1e-4 * i), &job);
    ASSERT_TRUE(s.ok()) << "job " << i << ": " << s.error_message();
    submitted[alice ? "alice" : "bob"].push_back(job.id());
  }
  crater::v1::StudyDefinition definition;
  {
    std::string values;
    for (int i = 0; i < members; ++i) values += (i ? ", " : "") + std::to_string(0.03 + 1e-4 * i);
    const auto parsed = google::protobuf::util::JsonStringToMessage(
        "{\"name\": \"load\", \"base\": " + NoOpSpec() +
            ", \"axes\": [{\"path\": \"projectile.drop_height\", \"values\": [" + values + "]}]}",
        &definition);
    ASSERT_TRUE(parsed.ok()) << parsed.ToString();
  }
  crater::v1::SubmitStudyRequest study_request;
  *study_request.mutable_study() = definition;
  crater::v1::Study study;
  {
    const grpc::Status s = studies_->SubmitStudy(As(kAlice).get(), study_request, &study);
    ASSERT_TRUE(s.ok()) << s.error_message();
  }
  const double submit_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - submit_started).count();
  const int total = 1 + jobs + members;
  std::printf("%d jobs and a %d-member study submitted in %.1f s\n", jobs, members, submit_seconds);

  // A third of the way, SIGKILL; the running solvers go on and the new daemon adopts them.
  ASSERT_TRUE(WaitFor([&] { return CountEnded() >= total / 3; }, std::chrono::minutes(15)))
      << CountEnded() << " of " << total << " ended";
  const int status = process_->Kill(SIGKILL);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  StartProcess("craterd-2.log");
  ASSERT_TRUE(WaitFor([&] { return CountEnded() == total; }, std::chrono::minutes(20)))
      << CountEnded() << " of " << total << " ended";
  // ListJobs shows a job's state from its log, a moment before the scheduler has settled it in
  // the store (with its result's checksum): wait for the store too.
  EXPECT_TRUE(WaitFor(
      [&] {
        craterd::JobStore store(data_dir_ / "jobs.sqlite");
        return store.WithState(crater::v1::QUEUED).empty() &&
               store.WithState(crater::v1::RUNNING).empty();
      },
      std::chrono::minutes(5)));

  // Nothing lost, nothing extra: the accepted jobs and the study's members, each SUCCEEDED
  // once, with its result's checksum the store's.
  const std::vector<Job> all = AllJobs();
  ASSERT_EQ(static_cast<int>(all.size()), total);
  // The study ends a moment after its last member (the monitor's poll, then its HDF5 file).
  EXPECT_TRUE(
      WaitFor([&] { return Ended(GetStudy(study.id()).state()); }, std::chrono::minutes(5)));
  study = GetStudy(study.id());
  EXPECT_EQ(study.state(), crater::v1::SUCCEEDED) << study.reason();
  EXPECT_EQ(study.members_succeeded(), members);
  std::set<std::string> member_ids;
  for (const auto& m : study.members()) member_ids.insert(m.job_id());
  EXPECT_EQ(static_cast<int>(member_ids.size()), members);
  std::set<std::string> expected(member_ids);
  for (const auto& [owner, ids] : submitted) expected.insert(ids.begin(), ids.end());
  std::set<std::string> listed;
  for (const Job& job : all) {
    listed.insert(job.id());
    EXPECT_EQ(job.state(), crater::v1::SUCCEEDED) << job.id() << ": " << job.reason();
    const fs::path result = JobDir(job.id()) / "result.h5";
    ASSERT_EQ(job.result_sha256().size(), 64u) << job.id();
    EXPECT_EQ(crater::io::file_sha256(result), job.result_sha256()) << job.id();
    ExpectRanOnce(job);
  }
  EXPECT_EQ(listed, expected);

  // Each owner's jobs started oldest first; between owners the fair share: while both had jobs
  // queued, neither got more than max_concurrent_jobs + 1 starts ahead of the other.
  std::vector<Job> by_start = all;
  std::sort(by_start.begin(), by_start.end(), [](const Job& a, const Job& b) {
    return Nanos(a.start_time()) < Nanos(b.start_time());
  });
  std::map<std::string, std::vector<std::string>> started;
  for (const Job& job : by_start) {
    if (member_ids.count(job.id()) == 0) started[job.owner()].push_back(job.id());
  }
  EXPECT_EQ(started["alice"], submitted["alice"]) << "alice's jobs in their order";
  EXPECT_EQ(started["bob"], submitted["bob"]) << "bob's jobs in their order";
  const std::size_t bobs = submitted["bob"].size();
  std::map<std::string, std::size_t> count;
  int worst = 0;
  for (const Job& job : by_start) {
    if (job.id() == bed_job.id()) continue;  // it ran alone, preparing the bed
    ++count[job.owner()];
    if (count["bob"] >= bobs) break;  // bob has nothing left queued
    worst = std::max(worst, static_cast<int>(std::max(count["alice"], count["bob"]) -
                                             std::min(count["alice"], count["bob"])));
  }
  EXPECT_LE(worst, 3) << "the fair share between alice (jobs and a study) and bob";
  std::printf(
      "%d jobs ended SUCCEEDED once each across a SIGKILL; fair share: at most %d starts "
      "between owners\n",
      total, worst);
  const int stopped = process_->Kill(SIGTERM);
  EXPECT_TRUE(WIFEXITED(stopped) && WEXITSTATUS(stopped) == 0)
      << ReadText(data_dir_ / "craterd-2.log");
}

// CRATER_LOAD_WATCHERS watchers (default 100) follow one job from submission to its end while
// 10 more read one message each and then stall (tiny flow-control windows, so the daemon's
// writes to them block): every watcher gets every event once, in order; the stalled ones hold
// nobody up, and deliver the rest once they read again.
TEST_F(LoadTest, HundredWatchersAndTenStalledOnes) {
  const int watchers = EnvInt("CRATER_LOAD_WATCHERS", 100);
  constexpr int kStalled = 10;
  StartProcess("craterd.log");
  Job job;
  ASSERT_TRUE(Submit(kAlice, TinySpec(), &job).ok());

  grpc::ChannelArguments stalled_args;
  stalled_args.SetInt(GRPC_ARG_HTTP2_BDP_PROBE, 0);
  stalled_args.SetInt(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES, 1024);
  stalled_args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
  struct Stalled {
    std::unique_ptr<ImpactService::Stub> stub;
    std::unique_ptr<grpc::ClientContext> context;
    std::unique_ptr<grpc::ClientReader<crater::v1::WatchJobResponse>> reader;
    std::vector<JobEvent> events;
  };
  std::vector<Stalled> stalled(kStalled);
  for (auto& s : stalled) {
    s.stub = ImpactService::NewStub(grpc::CreateCustomChannel(
        "127.0.0.1:" + std::to_string(port_), grpc::InsecureChannelCredentials(), stalled_args));
    s.context = As(kAlice);
    crater::v1::WatchJobRequest request;
    request.set_job_id(job.id());
    s.reader = s.stub->WatchJob(s.context.get(), request);
    crater::v1::WatchJobResponse first;
    ASSERT_TRUE(s.reader->Read(&first));
    if (first.has_event()) s.events.push_back(first.event());
  }

  std::vector<WatchResult> results(static_cast<std::size_t>(watchers));
  std::vector<std::thread> threads;
  for (int i = 0; i < watchers; ++i) {
    threads.emplace_back(
        [&, i] { results[static_cast<std::size_t>(i)] = Watch(kAlice, job.id(), 0); });
  }
  // While they watch, the daemon answers others at once.
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const auto asked = std::chrono::steady_clock::now();
  EXPECT_TRUE(Serving());
  Job shown;
  EXPECT_TRUE(GetJob(kAlice, job.id(), &shown).ok());
  const double answer_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - asked).count();
  EXPECT_LT(answer_seconds, 5.0) << "a health check and a GetJob beside the watchers";
  for (auto& t : threads) t.join();

  ASSERT_TRUE(WaitUntilStored(job.id(), crater::v1::SUCCEEDED, std::chrono::seconds(600)));
  std::vector<std::uint64_t> expected;
  for (const auto& e : crater::read_event_log(JobDir(job.id()) / "events.log"))
    expected.push_back(e.seq());
  ASSERT_GT(expected.size(), 10u);
  for (int i = 0; i < watchers; ++i) {
    const WatchResult& w = results[static_cast<std::size_t>(i)];
    ASSERT_TRUE(w.status.ok()) << "watcher " << i << ": " << w.status.error_message();
    std::vector<std::uint64_t> seqs;
    for (const auto& e : w.events) seqs.push_back(e.seq());
    EXPECT_EQ(seqs, expected) << "watcher " << i << ": every event once, in order";
    EXPECT_EQ(FinalState(w), crater::v1::SUCCEEDED) << "watcher " << i;
  }
  for (int i = 0; i < kStalled; ++i) {
    Stalled& s = stalled[static_cast<std::size_t>(i)];
    crater::v1::WatchJobResponse response;
    while (s.reader->Read(&response)) {
      if (response.has_event()) s.events.push_back(response.event());
    }
    EXPECT_TRUE(s.reader->Finish().ok()) << "stalled watcher " << i;
    std::vector<std::uint64_t> seqs;
    for (const auto& e : s.events) seqs.push_back(e.seq());
    EXPECT_EQ(seqs, expected) << "stalled watcher " << i << ", once it reads again";
  }
  Job done;
  ASSERT_TRUE(GetJob(kAlice, job.id(), &done).ok());
  EXPECT_EQ(crater::io::file_sha256(JobDir(job.id()) / "result.h5"), done.result_sha256());
  std::printf(
      "%zu events to each of %d watchers and %d stalled ones; a GetJob beside them "
      "answered in %.3f s\n",
      expected.size(), watchers, kStalled, answer_seconds);
}

}  // namespace
