// craterd's bed operations over a real loopback port: PrepareBed (a job of kind BED that runs
// crater-solve --bed-only), ListBeds (the beds of the shared cache, from their JSON sidecars),
// impacts that reuse a prepared bed, and the store's upgrade of a data directory from before
// job kinds.
#include <sqlite3.h>

#include "service_test_support.hpp"

namespace {

using namespace service_test;

class ServiceBedTest : public ServiceTest {
 protected:
  grpc::Status Prepare(const char* token, const std::string& spec, Job* job,
                       const std::string& request_id = "") {
    crater::v1::PrepareBedRequest request;
    request.set_spec_json(spec);
    request.set_request_id(request_id);
    return stub_->PrepareBed(As(token).get(), request, job);
  }

  grpc::Status Beds(const char* token, crater::v1::ListBedsResponse* response) {
    return stub_->ListBeds(As(token).get(), crater::v1::ListBedsRequest(), response);
  }

  // The solver's terminal event comes just before it exits and flushes its stdout (solver.log).
  void WaitForSolverExit(const std::string& id) {
    for (int i = 0; i < 300 && SolverProcesses(JobDir(id)) > 0; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    EXPECT_EQ(SolverProcesses(JobDir(id)), 0) << "the solver of job " << id << " is still running";
  }

  grpc::Status Result(const std::string& id, crater::v1::RunSummary* summary) {
    crater::v1::GetResultRequest request;
    request.set_job_id(id);
    return stub_->GetResult(As(kAlice).get(), request, summary);
  }
};

// A bed prepared ahead, listed, and reused by an impact with the same bed settings that was
// submitted while the bed was still being prepared (it waits QUEUED for it).
TEST_F(ServiceBedTest, PreparedBedIsListedAndReused) {
  StartDaemon(/*ranks=*/1, /*concurrent=*/2);
  crater::v1::ListBedsResponse none;
  ASSERT_TRUE(Beds(kAlice, &none).ok());
  EXPECT_EQ(none.beds_size(), 0);

  Job bed_job, impact;
  ASSERT_TRUE(Prepare(kAlice, TinySpec(), &bed_job, "bed-tiny").ok());
  EXPECT_EQ(bed_job.kind(), crater::v1::BED);
  EXPECT_EQ(bed_job.state(), crater::v1::QUEUED);
  EXPECT_EQ(bed_job.owner(), "alice");
  EXPECT_GT(bed_job.grains(), 1000);
  ASSERT_FALSE(bed_job.bed_hash().empty());
  // Idempotent like SubmitImpact; one request_id namespace for both kinds.
  Job again;
  ASSERT_TRUE(Prepare(kAlice, TinySpec(), &again, "bed-tiny").ok());
  EXPECT_EQ(again.id(), bed_job.id());
  EXPECT_EQ(Submit(kAlice, TinySpec(), &again, "bed-tiny").error_code(),
            StatusCode::ALREADY_EXISTS);

  const std::string impact_spec =
      TinySpec([](auto& s) { s.mutable_projectile()->set_drop_height(0.1); });
  ASSERT_TRUE(Submit(kAlice, impact_spec, &impact).ok());
  EXPECT_EQ(impact.kind(), crater::v1::IMPACT);
  EXPECT_EQ(impact.bed_hash(), bed_job.bed_hash());
  const fs::path bed_file = crater::cached_bed_file(data_dir_ / "beds", bed_job.bed_hash());
  bool impact_started_early = false;
  while (!fs::exists(bed_file)) {
    Job b, i;
    ASSERT_TRUE(GetJob(kAlice, bed_job.id(), &b).ok());
    ASSERT_TRUE(GetJob(kAlice, impact.id(), &i).ok());
    if (b.state() != crater::v1::QUEUED && b.state() != crater::v1::RUNNING) break;
    if (fs::exists(bed_file)) break;  // the scheduler may have started the impact since
    if (i.state() != crater::v1::QUEUED) {
      impact_started_early = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  EXPECT_FALSE(impact_started_early) << "the impact started while its bed was being prepared";

  const WatchResult watch = Watch(kAlice, bed_job.id(), 0);
  ASSERT_TRUE(watch.status.ok()) << watch.status.error_message();
  ASSERT_EQ(FinalState(watch), crater::v1::SUCCEEDED) << watch.events.back().DebugString();
  ExpectContiguous(watch.events, 1);
  int progress = 0;
  bool bed_phase = false;
  for (const JobEvent& e : watch.events) {
    progress += e.has_progress() ? 1 : 0;
    EXPECT_FALSE(e.has_summary() || e.has_kinematics() || e.has_temperature())
        << "no impact in a BED job";
    bed_phase = bed_phase || (e.has_state() && e.state().state() == crater::v1::RUNNING &&
                              e.state().phase() == "bed");
    EXPECT_FALSE(e.has_state() && e.state().phase() == "impact");
  }
  EXPECT_TRUE(bed_phase);
  EXPECT_GT(progress, 0);
  WaitForSolverExit(bed_job.id());
  EXPECT_FALSE(fs::exists(JobDir(bed_job.id()) / "result.h5"));
  EXPECT_NE(ReadText(JobDir(bed_job.id()) / "solver.log").find("bed prepared"), std::string::npos);

  // The bed, listed for every user (beds are shared), with the job's hash.
  crater::v1::ListBedsResponse listed, bobs_view;
  ASSERT_TRUE(Beds(kAlice, &listed).ok());
  ASSERT_EQ(listed.beds_size(), 1);
  const crater::v1::Bed& bed = listed.beds(0);
  EXPECT_EQ(bed.bed_hash(), bed_job.bed_hash());
  EXPECT_GT(bed.grains(), 1000);
  EXPECT_GE(bed.inserted_grains(), bed.grains());
  EXPECT_LE(bed.inserted_grains(), bed_job.grains());
  EXPECT_GT(bed.packing_fraction(), 0.4);
  EXPECT_LT(bed.packing_fraction(), 0.8);
  EXPECT_GT(bed.bed_height_m(), 0.0);
  EXPECT_GT(bed.container_diameter_m(), 0.0);
  EXPECT_FALSE(bed.bed_spec_json().empty());
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  EXPECT_GT(bed.prepared_time().seconds(),
            std::chrono::duration_cast<std::chrono::seconds>(now).count() - 600);
  ASSERT_TRUE(Beds(kBob, &bobs_view).ok());
  ASSERT_EQ(bobs_view.beds_size(), 1);
  EXPECT_EQ(bobs_view.beds(0).SerializeAsString(), bed.SerializeAsString());
  std::printf("bed %s: %lld grains (%lld inserted), phi = %.3f, height %.4f m\n",
              bed.bed_hash().c_str(), static_cast<long long>(bed.grains()),
              static_cast<long long>(bed.inserted_grains()), bed.packing_fraction(),
              bed.bed_height_m());

  // A BED job has no result.
  crater::v1::RunSummary summary;
  const grpc::Status no_result = Result(bed_job.id(), &summary);
  EXPECT_EQ(no_result.error_code(), StatusCode::FAILED_PRECONDITION);
  EXPECT_NE(no_result.error_message().find("BED job"), std::string::npos)
      << no_result.error_message();
  crater::v1::DownloadResultRequest download;
  download.set_job_id(bed_job.id());
  auto context = As(kAlice);
  auto chunks = stub_->DownloadResult(context.get(), download);
  crater::v1::ResultChunk chunk;
  EXPECT_FALSE(chunks->Read(&chunk));
  EXPECT_EQ(chunks->Finish().error_code(), StatusCode::FAILED_PRECONDITION);

  // The impact loaded the prepared bed instead of preparing its own.
  const WatchResult impact_watch = Watch(kAlice, impact.id(), 0);
  ASSERT_EQ(FinalState(impact_watch), crater::v1::SUCCEEDED)
      << impact_watch.events.back().DebugString();
  WaitForSolverExit(impact.id());
  const std::string impact_log = ReadText(JobDir(impact.id()) / "solver.log");
  EXPECT_NE(impact_log.find("reusing the prepared bed"), std::string::npos) << impact_log;
  EXPECT_EQ(impact_log.find("bed prepared"), std::string::npos) << impact_log;
  ASSERT_TRUE(Result(impact.id(), &summary).ok());
  EXPECT_EQ(summary.grains(), bed.grains());

  // Preparing the same bed again finds it and ends at once; still one bed.
  Job repeat;
  ASSERT_TRUE(Prepare(kBob, TinySpec(), &repeat).ok());
  ASSERT_EQ(FinalState(Watch(kBob, repeat.id(), 0)), crater::v1::SUCCEEDED);
  WaitForSolverExit(repeat.id());
  EXPECT_NE(ReadText(JobDir(repeat.id()) / "solver.log").find("already prepared"),
            std::string::npos);
  EXPECT_EQ(ReadText(JobDir(repeat.id()) / "solver.log").find("bed prepared"), std::string::npos);
  ASSERT_TRUE(Beds(kAlice, &listed).ok());
  EXPECT_EQ(listed.beds_size(), 1);

  // Both kinds in one job list, each with its kind.
  crater::v1::ListJobsResponse jobs;
  ASSERT_TRUE(stub_->ListJobs(As(kAlice).get(), crater::v1::ListJobsRequest(), &jobs).ok());
  ASSERT_EQ(jobs.jobs_size(), 2);
  EXPECT_EQ(jobs.jobs(0).id(), impact.id());
  EXPECT_EQ(jobs.jobs(0).kind(), crater::v1::IMPACT);
  EXPECT_EQ(jobs.jobs(1).id(), bed_job.id());
  EXPECT_EQ(jobs.jobs(1).kind(), crater::v1::BED);
  EXPECT_TRUE(Serving());
}

TEST_F(ServiceBedTest, BadBedRequestsGetTheRightStatus) {
  StartDaemon();
  Job job;
  auto expect = [](const grpc::Status& s, StatusCode code, const std::string& starts_with) {
    EXPECT_EQ(s.error_code(), code) << s.error_message();
    EXPECT_EQ(s.error_message().rfind(starts_with, 0), 0u) << s.error_message();
  };
  expect(
      Prepare(kAlice, TinySpec([](auto& s) { s.mutable_projectile()->set_diameter(0.2); }), &job),
      StatusCode::INVALID_ARGUMENT, "projectile.diameter");
  expect(Prepare(kAlice, "{\"container\": ", &job), StatusCode::INVALID_ARGUMENT, "spec_json");
  expect(Prepare(kAlice, "", &job), StatusCode::INVALID_ARGUMENT, "spec_json: required");
  expect(Prepare(kBob, TinySpec([](auto& s) {
                   s.mutable_size_distribution(2)->set_count(150'000);
                   s.mutable_container()->set_height(2.0);
                 }),
                 &job),
         StatusCode::INVALID_ARGUMENT, "size_distribution");
  expect(Prepare(kAlice, TinySpec(), &job, "a/b"), StatusCode::INVALID_ARGUMENT, "request_id");
  expect(Prepare(nullptr, TinySpec(), &job), StatusCode::UNAUTHENTICATED, "authorization");
  crater::v1::ListBedsResponse beds;
  expect(Beds(nullptr, &beds), StatusCode::UNAUTHENTICATED, "authorization");
  expect(Beds("not-a-known-token-at-all", &beds), StatusCode::UNAUTHENTICATED, "authorization");

  // Sidecars that do not describe a ready bed are not listed.
  const fs::path cache = data_dir_ / "beds";
  std::ofstream(cache / "0123456789abcdef.json")
      << "{\"bed_hash\": \"0123456789abcdef\", \"grains\": 5}";  // no .h5
  std::ofstream(cache / "fedcba9876543210.h5") << "x";
  std::ofstream(cache / "fedcba9876543210.json") << "{not json";
  std::ofstream(cache / "1111111111111111.h5") << "x";
  std::ofstream(cache / "1111111111111111.json")
      << "{\"bed_hash\": \"2222222222222222\", \"grains\": 5}";
  ASSERT_TRUE(Beds(kAlice, &beds).ok());
  EXPECT_EQ(beds.beds_size(), 0);
  EXPECT_TRUE(Serving());
}

// A data directory written by a daemon from before job kinds and launcher handles: its jobs
// table has no kind column and a process_group number instead of a handle. The store adds
// both, the old jobs read back as impacts, and a process group becomes the local launcher's
// handle.
TEST_F(ServiceBedTest, OldStoreWithoutKindsStillOpens) {
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open((data_dir_ / "jobs.sqlite").c_str(), &db), SQLITE_OK);
    const char* sql = R"sql(
CREATE TABLE jobs (
  num INTEGER PRIMARY KEY AUTOINCREMENT, id TEXT NOT NULL UNIQUE, owner TEXT NOT NULL,
  state INTEGER NOT NULL, reason TEXT NOT NULL DEFAULT '', create_ns INTEGER NOT NULL,
  start_ns INTEGER NOT NULL DEFAULT 0, finish_ns INTEGER NOT NULL DEFAULT 0,
  request_id TEXT NOT NULL DEFAULT '', spec_json TEXT NOT NULL, grains INTEGER NOT NULL DEFAULT 0,
  bed_hash TEXT NOT NULL DEFAULT '', last_seq INTEGER NOT NULL DEFAULT 0,
  process_group INTEGER NOT NULL DEFAULT 0);
INSERT INTO jobs (id, owner, state, reason, create_ns, finish_ns, spec_json, grains, last_seq, process_group)
  VALUES ('00000000000000aa', 'alice', 4, 'an old failure', 1700000000000000000, 1700000001000000000, '{}', 5, 2, 4242);
)sql";
    char* error = nullptr;
    EXPECT_EQ(sqlite3_exec(db, sql, nullptr, nullptr, &error), SQLITE_OK) << (error ? error : "");
    sqlite3_free(error);
    sqlite3_close(db);
  }
  StartDaemon();
  Job old;
  ASSERT_TRUE(GetJob(kAlice, "00000000000000aa", &old).ok());
  EXPECT_EQ(old.kind(), crater::v1::IMPACT);
  EXPECT_EQ(old.state(), crater::v1::FAILED);
  EXPECT_EQ(old.reason(), "an old failure");
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open((data_dir_ / "jobs.sqlite").c_str(), &db), SQLITE_OK);
    sqlite3_stmt* select = nullptr;
    ASSERT_EQ(sqlite3_prepare_v2(db, "SELECT handle FROM jobs WHERE id = '00000000000000aa'", -1,
                                 &select, nullptr),
              SQLITE_OK);
    ASSERT_EQ(sqlite3_step(select), SQLITE_ROW);
    EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(select, 0)), "4242");
    sqlite3_finalize(select);
    sqlite3_close(db);
  }
  // New jobs of both kinds go into the upgraded table.
  Job bed_job;
  ASSERT_TRUE(Prepare(kAlice, TinySpec(), &bed_job).ok());
  Job cancelled;
  ASSERT_TRUE(Cancel(kAlice, bed_job.id(), &cancelled).ok());
  EXPECT_EQ(FinalState(Watch(kAlice, bed_job.id(), 0)), crater::v1::CANCELLED);
  StopDaemon();
  StartDaemon();  // the upgraded store opens again
  Job reread;
  ASSERT_TRUE(GetJob(kAlice, bed_job.id(), &reread).ok());
  EXPECT_EQ(reread.kind(), crater::v1::BED);
  EXPECT_EQ(reread.state(), crater::v1::CANCELLED);
}

}  // namespace
