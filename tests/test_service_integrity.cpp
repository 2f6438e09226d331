// Files damaged on disk after they were written, against a real craterd on a loopback port with
// real crater-solve runs (issue 32): result.h5 is checked against the checksum stored when its
// job ended (a flipped byte is refused by DownloadResult and the dashboard, naming the job); a
// job store from before those checksums still opens and serves; a prepared bed whose bytes no
// longer match its recorded checksum is set aside and prepared again, not used.
#include <sqlite3.h>

#include "crater/files/file_sha256.hpp"
#include "crater/spec/event_log.hpp"
#include "server/dashboard/http.hpp"
#include "service_test_support.hpp"

namespace {

using namespace service_test;

// XORs the byte in the middle of the file with 0xff (the file keeps its size), and returns the
// offset.
std::uintmax_t FlipMiddleByte(const fs::path& path) {
  const std::uintmax_t at = fs::file_size(path) / 2;
  std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
  file.seekg(static_cast<std::streamoff>(at));
  const char byte = static_cast<char>(file.get());
  file.seekp(static_cast<std::streamoff>(at));
  file.put(static_cast<char>(byte ^ '\xff'));
  EXPECT_TRUE(file.good()) << "cannot flip a byte of " << path;
  return at;
}

struct Download {
  grpc::Status status;
  std::string bytes;
  std::string sha256;  // the last chunk's
};

class IntegrityTest : public ServiceTest {
 protected:
  void StartWithDashboard() {
    daemon_ = std::make_unique<craterd::Daemon>(
        craterd::ParseConfig(ConfigText() + "dashboard { listen_address: \"127.0.0.1:0\" }\n",
                             data_dir_, fs::path(CRATER_BINARY_DIR) / "server"));
    daemon_->Start();
    Connect(daemon_->port());
    http_ = std::make_unique<httplib::Client>("127.0.0.1", daemon_->dashboard_port());
  }

  void TearDown() override {
    daemon_.reset();
    KillSolversUnder(data_dir_ / "jobs");
    ServiceTest::TearDown();
  }

  Download Fetch(const std::string& id, crater::v1::DownloadResultRequest::File file =
                                            crater::v1::DownloadResultRequest::RESULT_H5) {
    crater::v1::DownloadResultRequest request;
    request.set_job_id(id);
    request.set_file(file);
    auto context = As(kAlice);
    auto reader = stub_->DownloadResult(context.get(), request);
    Download d;
    crater::v1::ResultChunk chunk;
    while (reader->Read(&chunk)) {
      d.bytes += chunk.data();
      if (!chunk.sha256().empty()) d.sha256 = chunk.sha256();
    }
    d.status = reader->Finish();
    return d;
  }

  // Status and body of the dashboard's GET of path as alice.
  std::pair<int, std::string> DashboardGet(const std::string& path) {
    const auto login = http_->Post("/api/login", httplib::Params{{"token", kAlice}});
    EXPECT_TRUE(login && login->status == 303);
    const std::string cookie = login ? login->get_header_value("Set-Cookie") : "";
    const auto res = http_->Get(path, {{"Cookie", cookie.substr(0, cookie.find(';'))}});
    return res ? std::make_pair(res->status, res->body) : std::make_pair(-1, std::string());
  }

  Job RunToStored(const std::string& spec, crater::v1::JobState state) {
    Job job;
    EXPECT_TRUE(Submit(kAlice, spec, &job).ok());
    EXPECT_TRUE(WaitUntilStored(job.id(), state, std::chrono::seconds(600)))
        << "job " << job.id() << " did not end " << crater::v1::JobState_Name(state) << ": "
        << ReadText(JobDir(job.id()) / "solver.err");
    Job stored;
    EXPECT_TRUE(GetJob(kAlice, job.id(), &stored).ok());
    return stored;
  }

  std::unique_ptr<httplib::Client> http_;
};

TEST_F(IntegrityTest, AResultDamagedAfterItsJobEndedIsRefusedNamingTheJob) {
  StartWithDashboard();
  const Job job = RunToStored(TinySpec(), crater::v1::SUCCEEDED);
  const fs::path result = JobDir(job.id()) / "result.h5";
  ASSERT_EQ(job.result_sha256().size(), 64u) << "a checksum is stored when the job ends";
  EXPECT_EQ(job.result_sha256(), crater::io::file_sha256(result));
  // The solver's final event carries the same checksum: GetJob shows SUCCEEDED from the log a
  // moment before the store has settled the job, and must not show it without one.
  const auto last = crater::last_event(JobDir(job.id()) / "events.log");
  ASSERT_TRUE(last && last->has_state());
  EXPECT_EQ(last->state().state(), crater::v1::SUCCEEDED);
  EXPECT_EQ(last->state().result_sha256(), job.result_sha256());

  const Download good = Fetch(job.id());
  ASSERT_TRUE(good.status.ok()) << good.status.error_message();
  EXPECT_EQ(good.sha256, job.result_sha256());
  EXPECT_EQ(good.bytes, ReadText(result));

  const std::uintmax_t at = FlipMiddleByte(result);
  const Download bad = Fetch(job.id());
  EXPECT_EQ(bad.status.error_code(), StatusCode::DATA_LOSS) << bad.status.error_message();
  const std::string& why = bad.status.error_message();
  EXPECT_NE(why.find("result.h5 of job " + job.id() + " is damaged"), std::string::npos) << why;
  EXPECT_NE(why.find(job.result_sha256()), std::string::npos) << "names the stored checksum";
  EXPECT_TRUE(bad.bytes.empty()) << "nothing of the damaged file is sent (byte " << at << ")";

  const auto [status, body] = DashboardGet("/api/jobs/" + job.id() + "/files/result.h5");
  EXPECT_EQ(status, 500) << body.substr(0, 200);
  EXPECT_NE(body.find("result.h5 of job " + job.id() + " is damaged"), std::string::npos)
      << body.substr(0, 400);
  EXPECT_TRUE(Serving()) << "the daemon keeps serving";
  EXPECT_TRUE(Fetch(job.id(), crater::v1::DownloadResultRequest::RESULT_XMF).status.ok());

  FlipMiddleByte(result);  // the same byte back: the refusal was for that byte
  const Download restored = Fetch(job.id());
  EXPECT_TRUE(restored.status.ok()) << restored.status.error_message();
  EXPECT_EQ(restored.bytes, good.bytes);
  EXPECT_EQ(DashboardGet("/api/jobs/" + job.id() + "/files/result.h5").second, good.bytes);
}

// The jobs table as craterd wrote it before result checksums (every column up to resumed_from).
constexpr const char* kStoreBeforeChecksums = R"sql(
CREATE TABLE jobs (
  num INTEGER PRIMARY KEY AUTOINCREMENT, id TEXT NOT NULL UNIQUE, owner TEXT NOT NULL,
  state INTEGER NOT NULL, reason TEXT NOT NULL DEFAULT '', create_ns INTEGER NOT NULL,
  start_ns INTEGER NOT NULL DEFAULT 0, finish_ns INTEGER NOT NULL DEFAULT 0,
  request_id TEXT NOT NULL DEFAULT '', spec_json TEXT NOT NULL, grains INTEGER NOT NULL DEFAULT 0,
  bed_hash TEXT NOT NULL DEFAULT '', last_seq INTEGER NOT NULL DEFAULT 0,
  kind TEXT NOT NULL DEFAULT 'impact', handle TEXT NOT NULL DEFAULT '',
  resumes INTEGER NOT NULL DEFAULT 0, resumed_from TEXT NOT NULL DEFAULT '');
INSERT INTO jobs (id, owner, state, create_ns, start_ns, finish_ns, spec_json, last_seq)
  VALUES ('00000000000000aa', 'alice', 3, 1, 2, 3, '{}', 2);
)sql";

void ExecuteSql(const fs::path& store, const char* sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(store.c_str(), &db), SQLITE_OK);
  char* error = nullptr;
  const int rc = sqlite3_exec(db, sql, nullptr, nullptr, &error);
  EXPECT_EQ(rc, SQLITE_OK) << (error ? error : "");
  sqlite3_free(error);
  sqlite3_close(db);
}

TEST_F(IntegrityTest, AStoreFromBeforeChecksumsOpensAndServesItsResultsUnverified) {
  static_assert(crater::v1::SUCCEEDED == 3, "the row above is a SUCCEEDED job");
  const std::string id = "00000000000000aa";
  ExecuteSql(data_dir_ / "jobs.sqlite", kStoreBeforeChecksums);
  fs::create_directories(JobDir(id));
  crater::append_event(JobDir(id) / "events.log", crater::state_event(crater::v1::QUEUED, ""));
  crater::append_event(JobDir(id) / "events.log", crater::state_event(crater::v1::SUCCEEDED, ""));
  std::ofstream(JobDir(id) / "result.h5", std::ios::binary) << "a result from before checksums";

  StartWithDashboard();
  Job job;
  ASSERT_TRUE(GetJob(kAlice, id, &job).ok());
  EXPECT_EQ(job.state(), crater::v1::SUCCEEDED);
  EXPECT_EQ(job.result_sha256(), "") << "a job stored before checksums has none";
  const Download old = Fetch(id);
  ASSERT_TRUE(old.status.ok()) << old.status.error_message();
  EXPECT_EQ(old.bytes, "a result from before checksums");
  EXPECT_EQ(old.sha256, crater::io::file_sha256(JobDir(id) / "result.h5"));
  EXPECT_EQ(DashboardGet("/api/jobs/" + id + "/files/result.h5").second, old.bytes);

  // New jobs in the migrated store get their checksum.
  const Job fresh = RunToStored(TinySpec(), crater::v1::SUCCEEDED);
  EXPECT_EQ(fresh.result_sha256(), crater::io::file_sha256(JobDir(fresh.id()) / "result.h5"));
  ASSERT_TRUE(GetJob(kAlice, id, &job).ok());
  EXPECT_EQ(job.result_sha256(), "");
}

TEST_F(IntegrityTest, APreparedBedDamagedOnDiskIsSetAsideAndPreparedAgain) {
  StartDaemon();
  const std::string spec = TinySpec();
  Job bed_job;
  crater::v1::PrepareBedRequest request;
  request.set_spec_json(spec);
  ASSERT_TRUE(stub_->PrepareBed(As(kAlice).get(), request, &bed_job).ok());
  ASSERT_TRUE(WaitUntilStored(bed_job.id(), crater::v1::SUCCEEDED, std::chrono::seconds(600)));
  const fs::path beds = data_dir_ / "beds";
  const fs::path bed = crater::cached_bed_file(beds, bed_job.bed_hash());
  crater::v1::ListBedsResponse listed;
  ASSERT_TRUE(stub_->ListBeds(As(kAlice).get(), {}, &listed).ok());
  ASSERT_EQ(listed.beds_size(), 1);
  EXPECT_EQ(listed.beds(0).sha256(), crater::io::file_sha256(bed)) << "recorded at creation";

  FlipMiddleByte(bed);
  const std::string damaged = ReadText(bed);
  const Job impact = RunToStored(spec, crater::v1::SUCCEEDED);
  const std::string log = ReadText(JobDir(impact.id()) / "solver.log");
  EXPECT_NE(log.find("the prepared bed " + bed.string() + " is damaged"), std::string::npos) << log;
  EXPECT_NE(log.find("bed prepared"), std::string::npos) << "prepared again: " << log;
  EXPECT_EQ(log.find("reusing the prepared bed"), std::string::npos) << log;
  bool said = false;  // the job's own log says so, for its watchers
  crater::for_each_event(JobDir(impact.id()) / "events.log", [&](JobEvent&& e) {
    said = said ||
           (e.has_progress() && e.progress().message().find("is damaged") != std::string::npos);
  });
  EXPECT_TRUE(said);
  EXPECT_EQ(ReadText(bed.string() + ".damaged"), damaged) << "kept for inspection";
  ASSERT_TRUE(stub_->ListBeds(As(kAlice).get(), {}, &listed).ok());
  ASSERT_EQ(listed.beds_size(), 1) << "the set-aside bed is not listed";
  EXPECT_EQ(listed.beds(0).sha256(), crater::io::file_sha256(bed)) << "the new bed's checksum";
}

}  // namespace
