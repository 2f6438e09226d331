// craterd over a real loopback port: a Daemon on 127.0.0.1:0 with a temporary data directory
// (real SQLite), real crater-solve runs (on 2 ranks under mpirun, or srun in a Slurm job), and
// clients that use only the public gRPC API.
#include "service_test_support.hpp"

namespace {

using namespace service_test;

// Each test body runs with both launchers.
using LauncherServiceTest = WithLauncher<ServiceTest>;
INSTANTIATE_TEST_SUITE_P(Launchers, LauncherServiceTest, ::testing::Values("local", "slurm"),
                         LauncherName);

// The whole story of one impact on 2 ranks (mpirun, or srun in a Slurm job): submit, watch
// live to the end, resume a watch, fetch the summary and the HDF5 file.
TEST_P(LauncherServiceTest, SubmitWatchToTheEndAndDownload) {
  StartDaemon(/*ranks=*/2);
  ASSERT_TRUE(Serving());
  Job job;
  ASSERT_TRUE(Submit(kAlice, TinySpec(), &job).ok());
  EXPECT_EQ(job.state(), crater::v1::QUEUED);
  EXPECT_EQ(job.owner(), "alice");
  EXPECT_GT(job.grains(), 4000);

  const auto start = std::chrono::steady_clock::now();
  const WatchResult watch = Watch(kAlice, job.id(), 0);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(watch.status.ok()) << watch.status.error_message();
  ASSERT_EQ(FinalState(watch), crater::v1::SUCCEEDED) << watch.events.back().DebugString();
  ExpectContiguous(watch.events, 1);
  ASSERT_EQ(watch.events.front().state().state(), crater::v1::QUEUED);

  int kinematics = 0, slices = 0, progress = 0, summary_at = -1, running_at = -1;
  for (std::size_t i = 0; i < watch.events.size(); ++i) {
    const JobEvent& e = watch.events[i];
    if (e.has_state() && e.state().state() == crater::v1::RUNNING && running_at < 0)
      running_at = static_cast<int>(i);
    if (e.has_kinematics()) kinematics += summary_at < 0 ? 1 : 0;
    if (e.has_temperature()) slices += summary_at < 0 ? 1 : 0;
    if (e.has_progress()) ++progress;
    if (e.has_summary()) summary_at = static_cast<int>(i);
  }
  EXPECT_GE(running_at, 1);
  EXPECT_GT(progress, 0);
  EXPECT_GT(kinematics, 0) << "kinematics batches before the summary";
  EXPECT_GT(slices, 0) << "temperature slices before the summary";
  ASSERT_GE(summary_at, 0);
  EXPECT_EQ(summary_at, static_cast<int>(watch.events.size()) - 2)
      << "summary right before SUCCEEDED";
  EXPECT_GT(watch.events[static_cast<std::size_t>(summary_at)].summary().penetration_depth_m(),
            0.0);
  EXPECT_EQ(watch.events[static_cast<std::size_t>(summary_at)].summary().ranks(), 2);
  std::printf(
      "watched %zu events (%d kinematics batches, %d θ slices, %d progress, %d heartbeats) in %.1f "
      "s\n",
      watch.events.size(), kinematics, slices, progress, watch.heartbeats, seconds);

  // The job, listed and with its final seq; a resumed watch gets exactly the rest.
  Job done;
  ASSERT_TRUE(GetJob(kAlice, job.id(), &done).ok());
  EXPECT_EQ(done.state(), crater::v1::SUCCEEDED);
  EXPECT_EQ(done.last_seq(), watch.events.back().seq());
  EXPECT_TRUE(done.has_start_time() && done.has_finish_time());
  const std::uint64_t middle = watch.events.size() / 2;
  const WatchResult rest = Watch(kAlice, job.id(), middle);
  ASSERT_TRUE(rest.status.ok());
  ASSERT_EQ(rest.events.size(), watch.events.size() - middle);
  ExpectContiguous(rest.events, middle + 1);
  // Resuming after the last event of an ended job returns at once, empty.
  EXPECT_TRUE(Watch(kAlice, job.id(), done.last_seq()).events.empty());

  crater::v1::GetResultRequest result_request;
  result_request.set_job_id(job.id());
  crater::v1::RunSummary summary;
  ASSERT_TRUE(stub_->GetResult(As(kAlice).get(), result_request, &summary).ok());
  EXPECT_DOUBLE_EQ(
      summary.penetration_depth_m(),
      watch.events[static_cast<std::size_t>(summary_at)].summary().penetration_depth_m());

  // Download in chunks of at most 1 MiB; byte-identical to the stored file.
  crater::v1::DownloadResultRequest download;
  download.set_job_id(job.id());
  auto context = As(kAlice);
  auto reader = stub_->DownloadResult(context.get(), download);
  crater::v1::ResultChunk chunk;
  std::string bytes, sha;
  int chunks = 0;
  while (reader->Read(&chunk)) {
    EXPECT_EQ(chunk.offset(), bytes.size());
    EXPECT_LE(chunk.data().size(), 1u << 20);
    bytes += chunk.data();
    sha = chunk.sha256();
    ++chunks;
  }
  ASSERT_TRUE(reader->Finish().ok());
  const std::string stored = ReadText(JobDir(job.id()) / "result.h5");
  EXPECT_EQ(chunks, static_cast<int>((stored.size() + (1u << 20) - 1) >> 20));
  EXPECT_EQ(chunk.total_size(), stored.size());
  EXPECT_TRUE(bytes == stored) << "downloaded " << bytes.size() << " bytes, stored "
                               << stored.size();
  crater::io::Sha256 hash;
  hash.update(bytes);
  EXPECT_EQ(sha, hash.hex_digest());
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89HDF\r\n\x1a\n", 8)) << "an HDF5 file";
  std::printf("downloaded result.h5: %zu bytes in %d chunk(s), sha256 %s\n", bytes.size(), chunks,
              sha.c_str());

  // A broken download resumes from a byte offset.
  download.set_offset(stored.size() / 2);
  auto resume_context = As(kAlice);
  auto resumed = stub_->DownloadResult(resume_context.get(), download);
  std::string tail;
  while (resumed->Read(&chunk)) tail += chunk.data();
  ASSERT_TRUE(resumed->Finish().ok());
  EXPECT_TRUE(tail == stored.substr(stored.size() / 2));

  crater::v1::ListJobsRequest list;
  crater::v1::ListJobsResponse listed;
  ASSERT_TRUE(stub_->ListJobs(As(kAlice).get(), list, &listed).ok());
  ASSERT_EQ(listed.jobs_size(), 1);
  EXPECT_EQ(listed.jobs(0).id(), job.id());
  EXPECT_TRUE(Serving());
  if (launcher_ == "slurm") {  // Slurm agrees, and the batch script left the exit code
    ASSERT_TRUE(WaitUntilStored(job.id(), crater::v1::SUCCEEDED))
        << "craterd saw the Slurm job end";
    const SlurmJobView slurm = SlurmJobOf(job.id());
    EXPECT_EQ(slurm.state, "COMPLETED") << "Slurm job " << slurm.slurm_id;
    EXPECT_EQ(ReadText(JobDir(job.id()) / "exit_code"), "0\n");
    std::printf("Slurm job %s: %s\n", slurm.slurm_id.c_str(), slurm.state.c_str());
  }
}

// The same request_id returns the same job; with another spec it is refused.
TEST_F(ServiceTest, IdempotentSubmit) {
  StartDaemon();
  Job first, again, other;
  ASSERT_TRUE(Submit(kAlice, TinySpec(), &first, "sweep-h-0.05").ok());
  ASSERT_TRUE(Submit(kAlice, TinySpec(), &again, "sweep-h-0.05").ok());
  EXPECT_EQ(again.id(), first.id());
  const auto status =
      Submit(kAlice, TinySpec([](auto& s) { s.mutable_projectile()->set_drop_height(0.1); }),
             &other, "sweep-h-0.05");
  EXPECT_EQ(status.error_code(), StatusCode::ALREADY_EXISTS);
  EXPECT_NE(status.error_message().find(first.id()), std::string::npos) << status.error_message();
  // Another owner's request ids are their own.
  Job bobs;
  ASSERT_TRUE(Submit(kBob, TinySpec(), &bobs, "sweep-h-0.05").ok());
  EXPECT_NE(bobs.id(), first.id());
  crater::v1::ListJobsRequest list;
  crater::v1::ListJobsResponse listed;
  ASSERT_TRUE(stub_->ListJobs(As(kAlice).get(), list, &listed).ok());
  EXPECT_EQ(listed.jobs_size(), 1);
  // Clean up: bob's is still queued behind alice's (one job at a time).
  Job cancelled;
  ASSERT_TRUE(Cancel(kBob, bobs.id(), &cancelled).ok());
  EXPECT_EQ(cancelled.state(), crater::v1::CANCELLED);
  ASSERT_TRUE(Cancel(kAlice, first.id(), &cancelled).ok());
  EXPECT_EQ(FinalState(Watch(kAlice, first.id(), 0)), crater::v1::CANCELLED);
}

// Cancelling a running MPI job on 2 ranks stops all of it (mpirun's process group, or the
// Slurm job by scancel) and ends it CANCELLED.
TEST_P(LauncherServiceTest, CancelRunningJob) {
  StartDaemon(/*ranks=*/2);
  Job job;
  ASSERT_TRUE(Submit(kAlice, TinySpec(), &job).ok());
  const WatchResult until_progress =
      Watch(kAlice, job.id(), 0, [](const JobEvent& e) { return e.has_progress(); });
  ASSERT_FALSE(until_progress.events.empty());
  ASSERT_TRUE(until_progress.events.back().has_progress()) << "the solver is running";
  EXPECT_GT(SolverProcesses(JobDir(job.id())), 0);

  Job cancelling;
  ASSERT_TRUE(Cancel(kAlice, job.id(), &cancelling).ok());
  const WatchResult rest = Watch(kAlice, job.id(), until_progress.events.back().seq());
  ASSERT_TRUE(rest.status.ok());
  ASSERT_EQ(FinalState(rest), crater::v1::CANCELLED);
  EXPECT_NE(rest.events.back().state().reason().find("alice"), std::string::npos);
  ExpectContiguous(rest.events, until_progress.events.back().seq() + 1);
  EXPECT_EQ(SolverProcesses(JobDir(job.id())), 0) << "the solver is gone";
  if (launcher_ == "slurm") {
    const SlurmJobView slurm = SlurmJobOf(job.id());
    EXPECT_EQ(slurm.state, "CANCELLED") << "Slurm job " << slurm.slurm_id;
  }
  Job ended;
  ASSERT_TRUE(GetJob(kAlice, job.id(), &ended).ok());
  EXPECT_EQ(ended.state(), crater::v1::CANCELLED);
  EXPECT_EQ(Cancel(kAlice, job.id(), &ended).error_code(), StatusCode::FAILED_PRECONDITION);
  crater::v1::GetResultRequest result_request;
  result_request.set_job_id(job.id());
  crater::v1::RunSummary summary;
  EXPECT_EQ(stub_->GetResult(As(kAlice).get(), result_request, &summary).error_code(),
            StatusCode::FAILED_PRECONDITION);
}

// A time step the spec rules accept but the solver's stability check refuses (exit code 2).
TEST_F(ServiceTest, FailingJobEndsFailedWithReason) {
  StartDaemon();
  Job job;
  ASSERT_TRUE(Submit(kAlice, FailingSpec(data_dir_), &job).ok());
  const WatchResult watch = Watch(kAlice, job.id(), 0);
  ASSERT_TRUE(watch.status.ok());
  ASSERT_EQ(FinalState(watch), crater::v1::FAILED);
  ExpectContiguous(watch.events, 1);
  const std::string reason = watch.events.back().state().reason();
  EXPECT_EQ(reason.rfind("cannot load prepared bed", 0), 0u) << reason;
  Job failed;
  ASSERT_TRUE(GetJob(kAlice, job.id(), &failed).ok());
  EXPECT_EQ(failed.state(), crater::v1::FAILED);
  EXPECT_EQ(failed.reason(), reason);
  std::printf("reason: %s\n", reason.c_str());
  EXPECT_TRUE(Serving());
}

TEST_F(ServiceTest, BadInputsGetTheRightStatus) {
  StartDaemon();
  Job job;
  auto expect = [](const grpc::Status& s, StatusCode code, const std::string& starts_with) {
    EXPECT_EQ(s.error_code(), code) << s.error_message();
    EXPECT_EQ(s.error_message().rfind(starts_with, 0), 0u) << s.error_message();
  };
  expect(Submit(kAlice, "{\"projectile\": ", &job), StatusCode::INVALID_ARGUMENT, "spec_json");
  expect(Submit(kAlice, "", &job), StatusCode::INVALID_ARGUMENT, "spec_json: required");
  expect(Submit(kAlice, TinySpec([](auto& s) { s.mutable_projectile()->set_diameter(0.2); }), &job),
         StatusCode::INVALID_ARGUMENT, "projectile.diameter");
  expect(Submit(kAlice,
                TinySpec([](auto& s) { s.mutable_size_distribution(2)->set_count(60'000'000); }),
                &job),
         StatusCode::INVALID_ARGUMENT, "size_distribution");
  // 150 000 grains is within the spec rules but above bob's limit.
  expect(Submit(kBob, TinySpec([](auto& s) {
                  s.mutable_size_distribution(2)->set_count(150'000);
                  s.mutable_container()->set_height(2.0);  // room for the insertion cloud
                }),
                &job),
         StatusCode::INVALID_ARGUMENT, "size_distribution");
  expect(Submit(kAlice, std::string(300 * 1024, ' '), &job), StatusCode::INVALID_ARGUMENT,
         "spec_json");
  expect(Submit(kAlice, TinySpec(), &job, "../etc"), StatusCode::INVALID_ARGUMENT, "request_id");
  expect(Submit(nullptr, TinySpec(), &job), StatusCode::UNAUTHENTICATED, "authorization");
  expect(Submit("not-a-known-token-at-all", TinySpec(), &job), StatusCode::UNAUTHENTICATED,
         "authorization");
  auto no_scheme = As(nullptr);
  no_scheme->AddMetadata("authorization", kAlice);
  crater::v1::GetJobRequest get;
  get.set_job_id("0123456789abcdef");
  expect(stub_->GetJob(no_scheme.get(), get, &job), StatusCode::UNAUTHENTICATED, "authorization");

  for (const std::string id :
       {"../../etc/passwd", "0123456789ABCDEF", "0123456789abcde/", "", "jobs"}) {
    expect(GetJob(kAlice, id, &job), StatusCode::INVALID_ARGUMENT, "job_id");
  }
  expect(GetJob(kAlice, "0123456789abcdef", &job), StatusCode::NOT_FOUND, "job_id");

  // Bob's job (it fails fast): alice may not see or cancel it, the admin may.
  Job bobs;
  ASSERT_TRUE(Submit(kBob, FailingSpec(data_dir_), &bobs).ok());
  expect(GetJob(kAlice, bobs.id(), &job), StatusCode::PERMISSION_DENIED, "job_id");
  expect(Cancel(kAlice, bobs.id(), &job), StatusCode::PERMISSION_DENIED, "job_id");
  EXPECT_TRUE(GetJob(kAdmin, bobs.id(), &job).ok());
  crater::v1::ListJobsRequest list;
  crater::v1::ListJobsResponse listed;
  list.set_owner("bob");
  expect(stub_->ListJobs(As(kAlice).get(), list, &listed), StatusCode::PERMISSION_DENIED, "owner");
  ASSERT_TRUE(stub_->ListJobs(As(kAdmin).get(), list, &listed).ok());
  EXPECT_EQ(listed.jobs_size(), 1);
  list.set_owner("");
  list.set_page_token("abc");
  expect(stub_->ListJobs(As(kAlice).get(), list, &listed), StatusCode::INVALID_ARGUMENT,
         "page_token");
  list.set_page_token("");
  list.set_page_size(-1);
  expect(stub_->ListJobs(As(kAlice).get(), list, &listed), StatusCode::INVALID_ARGUMENT,
         "page_size");
  crater::v1::WatchJobRequest watch;
  watch.set_job_id("../" + bobs.id());
  auto context = As(kBob);
  auto reader = stub_->WatchJob(context.get(), watch);
  crater::v1::WatchJobResponse response;
  EXPECT_FALSE(reader->Read(&response));
  EXPECT_EQ(reader->Finish().error_code(), StatusCode::INVALID_ARGUMENT);
  crater::v1::DownloadResultRequest download;
  download.set_job_id(bobs.id());
  auto download_context = As(kBob);
  auto chunks = stub_->DownloadResult(download_context.get(), download);
  crater::v1::ResultChunk chunk;
  EXPECT_FALSE(chunks->Read(&chunk));
  EXPECT_EQ(chunks->Finish().error_code(), StatusCode::FAILED_PRECONDITION);

  EXPECT_EQ(FinalState(Watch(kBob, bobs.id(), 0)), crater::v1::FAILED);
  EXPECT_TRUE(Serving()) << "the daemon is still healthy";
}

// Jobs live in SQLite and their directories: a new daemon on the same data directory lists
// them and replays their event logs.
TEST_F(ServiceTest, RestartKeepsFinishedJobs) {
  StartDaemon();
  Job failed, cancelled;
  ASSERT_TRUE(Submit(kAlice, FailingSpec(data_dir_), &failed, "before-restart").ok());
  const WatchResult before = Watch(kAlice, failed.id(), 0);
  ASSERT_EQ(FinalState(before), crater::v1::FAILED);
  ASSERT_TRUE(Submit(kAlice, FailingSpec(data_dir_), &cancelled).ok());
  Job ignored;
  Cancel(kAlice, cancelled.id(), &ignored);  // queued or just started
  ASSERT_EQ(FinalState(Watch(kAlice, cancelled.id(), 0)), crater::v1::CANCELLED);
  StopDaemon();

  StartDaemon();
  crater::v1::ListJobsRequest list;
  list.set_page_size(1);  // and page through them
  crater::v1::ListJobsResponse first_page, second_page;
  ASSERT_TRUE(stub_->ListJobs(As(kAlice).get(), list, &first_page).ok());
  ASSERT_EQ(first_page.jobs_size(), 1);
  EXPECT_EQ(first_page.jobs(0).id(), cancelled.id());
  EXPECT_EQ(first_page.jobs(0).state(), crater::v1::CANCELLED);
  ASSERT_FALSE(first_page.next_page_token().empty());
  list.set_page_token(first_page.next_page_token());
  ASSERT_TRUE(stub_->ListJobs(As(kAlice).get(), list, &second_page).ok());
  ASSERT_EQ(second_page.jobs_size(), 1);
  EXPECT_EQ(second_page.jobs(0).id(), failed.id());
  EXPECT_EQ(second_page.jobs(0).state(), crater::v1::FAILED);
  EXPECT_TRUE(second_page.next_page_token().empty());

  const WatchResult replay = Watch(kAlice, failed.id(), 0);
  ASSERT_EQ(replay.events.size(), before.events.size());
  for (std::size_t i = 0; i < replay.events.size(); ++i) {
    EXPECT_EQ(replay.events[i].SerializeAsString(), before.events[i].SerializeAsString());
  }
  Job again;
  ASSERT_TRUE(Submit(kAlice, FailingSpec(data_dir_), &again, "before-restart").ok());
  EXPECT_EQ(again.id(), failed.id()) << "request ids survive the restart";
}

}  // namespace
