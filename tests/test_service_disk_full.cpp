// A disk that fills during a run (issue 32): the data directory on a small filesystem of its own
// (a 48 MB tmpfs mounted over the test's data directory; the test skips, saying why, where
// mounting is not permitted), filled by a file of the test's until a running impact has no room
// left. The job must end FAILED with a reason naming the disk, the finished job before it must
// still download with its checksum, the queued job after it must wait QUEUED (not fail), the
// store and every event log must read back whole, submissions must be refused naming the disk,
// and the daemon must keep serving; once the file is removed, the queued job and a new one run
// and succeed.
#include <sys/mount.h>
#include <sys/statvfs.h>

#include <cerrno>
#include <cstring>

#include "crater/files/file_sha256.hpp"
#include "service_test_support.hpp"

namespace {

using namespace service_test;

// Bytes an unprivileged writer may still use on the filesystem of `dir`.
std::uintmax_t FreeBytes(const fs::path& dir) {
  struct statvfs s {};
  if (::statvfs(dir.c_str(), &s) != 0) return 0;
  return static_cast<std::uintmax_t>(s.f_bavail) * s.f_frsize;
}

class DiskFullTest : public ServiceTest {
 protected:
  void SetUp() override {
    ServiceTest::SetUp();
    if (::mount("tmpfs", data_dir_.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, "size=48m,mode=0700") !=
        0) {
      GTEST_SKIP() << "cannot mount a small tmpfs over the data directory (" << std::strerror(errno)
                   << "): the test needs CAP_SYS_ADMIN (root, or a container allowed to mount)";
    }
    mounted_ = true;
    filler_ = data_dir_ / "filler";
    // 1 MB must stay free for a job to start or be accepted; a 1 MB reserve lets the daemon
    // record how a job ended on a full disk.
    config_extra_ = "min_free_disk_mb: 1\ndisk_reserve_mb: 1\n";
  }

  void TearDown() override {
    daemon_.reset();
    KillSolversUnder(data_dir_ / "jobs");
    if (mounted_) ::umount2(data_dir_.c_str(), MNT_DETACH);
    ServiceTest::TearDown();
  }

  // Fills the filesystem with one file until `leave` bytes are free (as the test sees it).
  void FillLeaving(std::uintmax_t leave) {
    const std::uintmax_t free = FreeBytes(data_dir_);
    ASSERT_GT(free, leave);
    std::ofstream filler(filler_, std::ios::binary | std::ios::app);
    const std::string block(1 << 16, 'x');
    for (std::uintmax_t left = free - leave; left > 0;) {
      const std::size_t n = static_cast<std::size_t>(std::min<std::uintmax_t>(left, block.size()));
      filler.write(block.data(), static_cast<std::streamsize>(n));
      left -= n;
    }
    filler.close();
    ASSERT_TRUE(filler.good()) << "the filler file could not be written";
  }

  Job Get(const std::string& id) {
    Job job;
    EXPECT_TRUE(GetJob(kAlice, id, &job).ok());
    return job;
  }

  Job WaitUntilEnded(const std::string& id) {
    Job job;
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::minutes(10);
    while (std::chrono::steady_clock::now() < give_up) {
      job = Get(id);
      if (job.state() == crater::v1::SUCCEEDED || job.state() == crater::v1::FAILED ||
          job.state() == crater::v1::CANCELLED)
        break;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    return job;
  }

  // The whole log must read (no torn or garbled record) with seqs 1, 2, ... and one terminal
  // event, its last.
  void ExpectWholeLog(const std::string& id, crater::v1::JobState state) {
    std::vector<JobEvent> log;
    try {
      log = crater::read_event_log(JobDir(id) / "events.log");
    } catch (const std::exception& e) {
      ADD_FAILURE() << "events.log of job " << id << " is damaged: " << e.what();
      return;
    }
    ExpectContiguous(log, 1);
    int terminal = 0;
    for (const auto& e : log) terminal += crater::is_terminal(e) ? 1 : 0;
    EXPECT_EQ(terminal, 1) << "job " << id;
    ASSERT_FALSE(log.empty());
    EXPECT_EQ(log.back().state().state(), state) << log.back().state().reason();
  }

  std::string DownloadSha256(const std::string& id) {
    crater::v1::DownloadResultRequest request;
    request.set_job_id(id);
    auto context = As(kAlice);
    auto reader = stub_->DownloadResult(context.get(), request);
    std::string bytes;
    crater::v1::ResultChunk chunk;
    while (reader->Read(&chunk)) bytes += chunk.data();
    const grpc::Status status = reader->Finish();
    EXPECT_TRUE(status.ok()) << status.error_message();
    crater::io::Sha256 sha;
    sha.update(bytes);
    return sha.hex_digest();
  }

  bool mounted_ = false;
  fs::path filler_;  // the test's file that fills the disk
};

TEST_F(DiskFullTest, AJobThatFillsTheDiskFailsNamingItAndTheServiceCarriesOn) {
  StartDaemon();
  ASSERT_TRUE(fs::exists(data_dir_ / "disk-reserve")) << "the reserve is made at start";

  // A job that ends well first: it prepares the bed the next ones load.
  Job first;
  ASSERT_TRUE(Submit(kAlice, TinySpec(), &first).ok());
  ASSERT_EQ(WaitUntilEnded(first.id()).state(), crater::v1::SUCCEEDED);
  ASSERT_TRUE(WaitUntilStored(first.id(), crater::v1::SUCCEEDED));
  const std::string first_sha = Get(first.id()).result_sha256();
  ASSERT_EQ(first_sha.size(), 64u);

  // A longer impact (a larger log and result than the room left) and one queued behind it.
  // 1.4 MB free: more than the 1 MB a start needs, less than the impact writes.
  const std::string longer = TinySpec([](auto& s) { s.mutable_stop()->set_max_time(0.06); });
  FillLeaving(1400u << 10);
  Job filling, queued;
  ASSERT_TRUE(Submit(kAlice, longer, &filling).ok());
  ASSERT_TRUE(Submit(kAlice, TinySpec(), &queued).ok());
  const Job failed = WaitUntilEnded(filling.id());
  ASSERT_EQ(failed.state(), crater::v1::FAILED) << failed.reason();
  EXPECT_NE(failed.reason().find("disk"), std::string::npos) << failed.reason();
  EXPECT_NE(failed.reason().find(data_dir_.string()), std::string::npos)
      << "names the data directory: " << failed.reason();
  EXPECT_TRUE(WaitUntilStored(filling.id(), crater::v1::FAILED)) << "the store is told too";
  std::printf("the job that filled the disk: %s\n", failed.reason().c_str());

  // While the disk is full: the queued job waits, submissions are refused naming the disk,
  // everything already there still reads.
  std::this_thread::sleep_for(std::chrono::seconds(3));
  EXPECT_EQ(Get(queued.id()).state(), crater::v1::QUEUED) << Get(queued.id()).reason();
  Job refused;
  const grpc::Status full = Submit(kAlice, TinySpec(), &refused);
  EXPECT_EQ(full.error_code(), StatusCode::RESOURCE_EXHAUSTED) << full.error_message();
  EXPECT_NE(full.error_message().find("data_dir"), std::string::npos) << full.error_message();
  EXPECT_NE(full.error_message().find("free"), std::string::npos) << full.error_message();
  EXPECT_TRUE(Serving());
  crater::v1::ListJobsResponse listed;
  ASSERT_TRUE(stub_->ListJobs(As(kAlice).get(), {}, &listed).ok());
  EXPECT_EQ(listed.jobs_size(), 3) << "the refused submission stored nothing";
  EXPECT_EQ(DownloadSha256(first.id()), first_sha) << "the earlier result is intact";
  EXPECT_EQ(crater::io::file_sha256(JobDir(first.id()) / "result.h5"), first_sha);
  ExpectWholeLog(first.id(), crater::v1::SUCCEEDED);
  ExpectWholeLog(filling.id(), crater::v1::FAILED);
  const auto stored = craterd::JobStore(data_dir_ / "jobs.sqlite").Get(queued.id());
  ASSERT_TRUE(stored.has_value());
  EXPECT_EQ(stored->state(), crater::v1::QUEUED);

  // Room again: the queued job runs, a new one is accepted and runs, the reserve is back.
  fs::remove(filler_);
  const Job later = WaitUntilEnded(queued.id());
  EXPECT_EQ(later.state(), crater::v1::SUCCEEDED) << later.reason();
  Job after;
  ASSERT_TRUE(Submit(kAlice, TinySpec(), &after).ok());
  EXPECT_EQ(WaitUntilEnded(after.id()).state(), crater::v1::SUCCEEDED);
  ASSERT_TRUE(WaitUntilStored(after.id(), crater::v1::SUCCEEDED));
  EXPECT_EQ(DownloadSha256(after.id()), Get(after.id()).result_sha256());
  ExpectWholeLog(queued.id(), crater::v1::SUCCEEDED);
  EXPECT_TRUE(fs::exists(data_dir_ / "disk-reserve")) << "the reserve is made again";
}

}  // namespace
