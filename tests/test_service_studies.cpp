// Studies through craterd with real crater-solve runs: a 2 heights x 2 packings x 2 impact
// points study on tiny, whose daemon is killed with SIGKILL mid-study and restarted (a separate
// craterd process), must end with 8 members each run exactly once, 2 beds prepared and a table
// whose aggregated rows equal those computed here from the members' own results; a cancelled
// study stops every member; another user's job is not kept waiting behind a study's members
// (fair share); bad studies are refused naming the field, and queue nothing.
#include <signal.h>

#include <cmath>
#include <set>

#include "crater/v1/study.grpc.pb.h"
#include "daemon_process.hpp"
#include "server/common/job_state.hpp"
#include "service_test_support.hpp"

namespace {

using namespace service_test;
using crater::v1::Study;
using crater::v1::StudyService;

using craterd::Ended;

class StudyServiceTest : public ServiceTest {
 protected:
  void TearDown() override {
    daemon_.reset();
    for (int i = 0; i < 50 && SolverProcesses(data_dir_ / "jobs") > 0; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    ServiceTest::TearDown();
  }

  void ConnectStudies(int port) {
    Connect(port);
    studies_ = StudyService::NewStub(channel_);
  }

  // The study file: tiny (shortened) as the base, then `rest`.
  static crater::v1::StudyDefinition Definition(const std::string& rest, double max_time = 0.02) {
    crater::v1::StudyDefinition study;
    const std::string base =
        TinySpec([&](crater::v1::SceneSpec& s) { s.mutable_stop()->set_max_time(max_time); });
    const auto status = google::protobuf::util::JsonStringToMessage(
        "{\"base\": " + base + ", " + rest + "}", &study);
    EXPECT_TRUE(status.ok()) << status.ToString();
    return study;
  }

  grpc::Status SubmitStudy(const crater::v1::StudyDefinition& definition, Study* study,
                           const char* token = kAlice) {
    crater::v1::SubmitStudyRequest request;
    *request.mutable_study() = definition;
    return studies_->SubmitStudy(As(token).get(), request, study);
  }

  Study GetStudy(const std::string& id) {
    crater::v1::GetStudyRequest request;
    request.set_study_id(id);
    Study study;
    EXPECT_TRUE(studies_->GetStudy(As(kAlice).get(), request, &study).ok());
    return study;
  }

  // Polls GetStudy until done(study) or 8 minutes passed.
  Study WaitFor(const std::string& id, const std::function<bool(const Study&)>& done) {
    Study study;
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::minutes(8);
    while (std::chrono::steady_clock::now() < give_up) {
      study = GetStudy(id);
      if (done(study)) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
    }
    return study;
  }

  std::vector<crater::v1::StudyEvent> WatchAll(const std::string& id) {
    crater::v1::WatchStudyRequest request;
    request.set_study_id(id);
    auto context = As(kAlice);
    auto reader = studies_->WatchStudy(context.get(), request);
    std::vector<crater::v1::StudyEvent> events;
    crater::v1::WatchStudyResponse response;
    while (reader->Read(&response)) {
      if (response.has_event()) events.push_back(response.event());
    }
    EXPECT_TRUE(reader->Finish().ok());
    return events;
  }

  std::unique_ptr<StudyService::Stub> studies_;
};

const char* kGrid = R"("name": "h x phi on tiny",
  "axes": [{"path": "projectile.drop_height", "values": [0.02, 0.05]},
           {"path": "bed.settling_friction", "values": [0.1, 0.3]}],
  "replicas": {"impact_points": [{"x": 0, "z": 0}, {"x": 0.004, "z": 0}]})";

// Mean and standard error of one observable over a point's runs, from the members' results.
std::pair<double, double> MeanAndSe(const std::vector<double>& x) {
  double mean = 0.0;
  for (const double v : x) mean += v / static_cast<double>(x.size());
  double squares = 0.0;
  for (const double v : x) squares += (v - mean) * (v - mean);
  const double sd = std::sqrt(squares / static_cast<double>(x.size() - 1));
  return {mean, sd / std::sqrt(static_cast<double>(x.size()))};
}

TEST_F(StudyServiceTest, GridStudySurvivesSigkillAndEveryMemberRunsOnce) {
  const fs::path config = data_dir_ / "craterd.conf";
  { std::ofstream(config) << ConfigText(1, 2); }
  auto first = std::make_unique<DaemonProcess>(config, data_dir_ / "craterd-1.log");
  ConnectStudies(first->WaitForPort());
  Study study;
  ASSERT_TRUE(SubmitStudy(Definition(kGrid), &study).ok());
  EXPECT_EQ(study.members_total(), 8);
  EXPECT_EQ(study.points(), 4);
  EXPECT_EQ(study.bed_hashes_size(), 2);
  // Kill it once some members have finished and others are still to come.
  study = WaitFor(study.id(),
                  [](const Study& s) { return s.members_succeeded() >= 2 || Ended(s.state()); });
  ASSERT_GE(study.members_succeeded(), 2);
  ASSERT_LT(study.members_succeeded(), 8) << "the study ended before the daemon could be killed";
  const int status = first->Kill(SIGKILL);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);

  DaemonProcess second(config, data_dir_ / "craterd-2.log");
  ConnectStudies(second.WaitForPort());
  study = WaitFor(study.id(), [](const Study& s) { return Ended(s.state()); });
  ASSERT_EQ(study.state(), crater::v1::SUCCEEDED) << study.reason();
  EXPECT_EQ(study.members_succeeded(), 8);

  // Every member exactly once: 8 distinct jobs, nothing else queued, each job's log with one
  // impact phase and one summary; 2 beds prepared, not 8.
  std::set<std::string> job_ids;
  for (const auto& m : study.members()) job_ids.insert(m.job_id());
  EXPECT_EQ(job_ids.size(), 8u);
  crater::v1::ListJobsResponse listed;
  ASSERT_TRUE(stub_->ListJobs(As(kAlice).get(), crater::v1::ListJobsRequest(), &listed).ok());
  EXPECT_EQ(listed.jobs_size(), 8);
  for (const auto& id : job_ids) {
    int running = 0, summaries = 0;
    for (const auto& e : crater::read_event_log(JobDir(id) / "events.log")) {
      // The solver says RUNNING once per phase ("bed", "impact"): a second run would say it again.
      running += e.has_state() && e.state().state() == crater::v1::RUNNING &&
                 e.state().phase() == "impact";
      summaries += e.has_summary();
    }
    EXPECT_EQ(running, 1) << id;
    EXPECT_EQ(summaries, 1) << id;
  }
  int beds = 0;
  for (const auto& entry : fs::directory_iterator(data_dir_ / "beds"))
    beds += entry.path().extension() == ".h5";
  EXPECT_EQ(beds, 2);

  // The table: 8 rows, 4 points whose statistics equal those of the members' own results.
  crater::v1::GetStudyTableRequest table_request;
  table_request.set_study_id(study.id());
  crater::v1::StudyTable table;
  ASSERT_TRUE(studies_->GetStudyTable(As(kAlice).get(), table_request, &table).ok());
  EXPECT_TRUE(table.complete());
  ASSERT_EQ(table.runs_size(), 8);
  ASSERT_EQ(table.points_size(), 4);
  std::map<int, std::vector<double>> depth, diameter;
  for (const auto& row : table.runs()) {
    crater::v1::GetResultRequest result_request;
    result_request.set_job_id(row.member().job_id());
    crater::v1::RunSummary summary;
    ASSERT_TRUE(stub_->GetResult(As(kAlice).get(), result_request, &summary).ok());
    EXPECT_EQ(row.summary().penetration_depth_m(), summary.penetration_depth_m());
    depth[row.member().point()].push_back(summary.penetration_depth_m());
    diameter[row.member().point()].push_back(summary.crater_diameter_m());
  }
  for (const auto& point : table.points()) {
    ASSERT_EQ(point.n(), 2);
    for (const auto& [name, values] :
         {std::pair{"penetration_depth_m", depth}, {"crater_diameter_m", diameter}}) {
      const auto [mean, se] = MeanAndSe(values.at(point.point()));
      const auto& stat = point.observables().at(name);
      EXPECT_NEAR(stat.mean(), mean, 1e-12 * std::abs(mean)) << name << " point " << point.point();
      EXPECT_NEAR(stat.se(), se, 1e-9 * std::abs(mean) + 1e-15)
          << name << " point " << point.point();
    }
  }
  EXPECT_EQ(table.points(3).parameters().at("projectile.drop_height"), "0.05");

  // The study's log, read after the restart: contiguous seqs, one row per member.
  const auto events = WatchAll(study.id());
  std::multiset<int> rows;
  for (std::size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ(events[i].seq(), i + 1);
    if (events[i].has_row()) rows.insert(events[i].row().member().index());
  }
  EXPECT_EQ(rows, (std::multiset<int>{0, 1, 2, 3, 4, 5, 6, 7}));
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back().state().state(), crater::v1::SUCCEEDED);
}

TEST_F(StudyServiceTest, CancelledStudyStopsEveryMember) {
  StartDaemon();
  ConnectStudies(daemon_->port());
  Study study;
  ASSERT_TRUE(
      SubmitStudy(
          Definition(R"("replicas": {"impact_points": [{"x": 0}, {"x": 0.002}, {"x": 0.004}]})",
                     0.1),
          &study)
          .ok());
  study = WaitFor(study.id(),
                  [](const Study& s) { return s.members_running() > 0 || Ended(s.state()); });
  ASSERT_EQ(study.members_running(), 1);
  {  // Nothing to download before the study has ended.
    crater::v1::DownloadStudyRequest download;
    download.set_study_id(study.id());
    auto context = As(kAlice);
    auto reader = studies_->DownloadStudy(context.get(), download);
    crater::v1::ResultChunk chunk;
    while (reader->Read(&chunk)) {
    }
    EXPECT_EQ(reader->Finish().error_code(), StatusCode::FAILED_PRECONDITION);
  }
  crater::v1::CancelStudyRequest cancel;
  cancel.set_study_id(study.id());
  ASSERT_TRUE(studies_->CancelStudy(As(kAlice).get(), cancel, &study).ok());
  study = WaitFor(study.id(), [](const Study& s) { return Ended(s.state()); });
  EXPECT_EQ(study.state(), crater::v1::CANCELLED);
  EXPECT_EQ(study.reason(), "cancelled by alice");
  EXPECT_EQ(study.members_cancelled(), 3);
  for (const auto& m : study.members()) {
    Job job;
    ASSERT_TRUE(GetJob(kAlice, m.job_id(), &job).ok());
    EXPECT_EQ(job.state(), crater::v1::CANCELLED) << m.job_id();
  }
  EXPECT_EQ(SolverProcesses(data_dir_ / "jobs"), 0);
  EXPECT_EQ(studies_->CancelStudy(As(kAlice).get(), cancel, &study).error_code(),
            StatusCode::FAILED_PRECONDITION);
}

// One solver at a time: Bob's single job, submitted while the first of Alice's three members
// runs, starts next, before her other two (oldest first would make him wait for all three).
TEST_F(StudyServiceTest, AnotherUsersJobRunsBeforeTheRestOfAStudy) {
  StartDaemon();
  ConnectStudies(daemon_->port());
  Study study;
  ASSERT_TRUE(
      SubmitStudy(
          Definition(R"("replicas": {"impact_points": [{"x": 0}, {"x": 0.002}, {"x": 0.004}]})"),
          &study)
          .ok());
  study = WaitFor(study.id(),
                  [](const Study& s) { return s.members_running() > 0 || Ended(s.state()); });
  ASSERT_EQ(study.members_running(), 1);
  Job bob;
  ASSERT_TRUE(Submit(kBob, TinySpec(), &bob).ok());
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::minutes(8);
  while (bob.state() == crater::v1::QUEUED && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    ASSERT_TRUE(GetJob(kBob, bob.id(), &bob).ok());
  }
  ASSERT_NE(bob.state(), crater::v1::QUEUED);
  // The jobs themselves (the study's own view follows them a moment later).
  study = GetStudy(study.id());
  ASSERT_EQ(study.members_size(), 3);
  std::vector<crater::v1::JobState> states;
  for (const auto& m : study.members()) {
    Job job;
    ASSERT_TRUE(GetJob(kAlice, m.job_id(), &job).ok());
    states.push_back(job.state());
  }
  EXPECT_EQ(states, (std::vector<crater::v1::JobState>{crater::v1::SUCCEEDED, crater::v1::QUEUED,
                                                       crater::v1::QUEUED}))
      << "a member of the study started before Bob's job";
  crater::v1::CancelStudyRequest cancel;
  cancel.set_study_id(study.id());
  ASSERT_TRUE(studies_->CancelStudy(As(kAlice).get(), cancel, &study).ok());
  ASSERT_TRUE(Cancel(kBob, bob.id(), &bob).ok());
  EXPECT_EQ(WaitFor(study.id(), [](const Study& s) { return Ended(s.state()); }).state(),
            crater::v1::CANCELLED);
  ASSERT_TRUE(WaitUntilStored(bob.id(), crater::v1::CANCELLED, std::chrono::seconds(60)));
}

TEST_F(StudyServiceTest, BadStudiesAreRefusedNamingTheFieldAndQueueNothing) {
  StartDaemon();
  ConnectStudies(daemon_->port());
  const auto refused = [&](const std::string& rest) {
    Study study;
    const grpc::Status s = SubmitStudy(Definition(rest), &study);
    EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT) << rest;
    return s.error_message();
  };
  EXPECT_EQ(refused(R"("axes": [{"path": "projectile.height", "values": [0.1]}])")
                .rfind("study.axes[0].path: \"projectile.height\" names no SceneSpec field", 0),
            0u);
  EXPECT_EQ(refused(R"("axes": [{"path": "bed.settling_friction", "values": [0.3, 20]}])")
                .rfind("study.axes[0] (bed.settling_friction) value 20 for bed.settling_friction: "
                       "bed.settling_friction: must be in",
                       0),
            0u);
  EXPECT_EQ(refused(R"("axes": [{"path": "projectile.drop_height"}])"),
            "study.axes[0]: is empty (an axis needs at least one value or case)");
  EXPECT_EQ(
      refused(R"("replicas": {"count": 201})"),
      "study: 201 members (1 points x 201 replicas) exceed the limit of 200 members per study");
  crater::v1::ListStudiesResponse listed;
  ASSERT_TRUE(
      studies_->ListStudies(As(kAlice).get(), crater::v1::ListStudiesRequest(), &listed).ok());
  EXPECT_EQ(listed.studies_size(), 0);
  crater::v1::ListJobsResponse jobs;
  ASSERT_TRUE(stub_->ListJobs(As(kAlice).get(), crater::v1::ListJobsRequest(), &jobs).ok());
  EXPECT_EQ(jobs.jobs_size(), 0);
  // Another user's study is not visible.
  Study study;
  ASSERT_TRUE(
      SubmitStudy(Definition(R"("axes": [{"path": "projectile.drop_height", "values": [0.02]}])"),
                  &study)
          .ok());
  crater::v1::GetStudyRequest get;
  get.set_study_id(study.id());
  EXPECT_EQ(studies_->GetStudy(As(kBob).get(), get, &study).error_code(),
            StatusCode::PERMISSION_DENIED);
  crater::v1::CancelStudyRequest cancel;
  cancel.set_study_id(get.study_id());
  EXPECT_TRUE(studies_->CancelStudy(As(kAlice).get(), cancel, &study).ok());
  EXPECT_EQ(WaitFor(get.study_id(), [](const Study& s) { return Ended(s.state()); }).state(),
            crater::v1::CANCELLED);
}

}  // namespace
