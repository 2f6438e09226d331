// The dashboard's study routes over HTTP against a real craterd (in this process) with a real
// study on tiny: the JSON of a study, its members and its table is the gRPC API's (the table
// parses back into exactly GetStudyTable's message); a user sees only their own studies and an
// admin everyone's; no session is 401, another user's study 403, a malformed id 400, an unknown
// one 404, for the JSON and the pages alike; cancel is POST only, refused to another user and
// to another origin, and stops the study for its owner (then 409); study.h5 is 409 until the
// study has ended and then DownloadStudy's bytes. The page itself, its chart
// and its numbers in a browser: py_dashboard_study_browser.
#include <google/protobuf/util/message_differencer.h>

#include "crater/v1/study.grpc.pb.h"
#include "server/common/job_state.hpp"
#include "server/dashboard/http.hpp"
#include "service_test_support.hpp"

namespace {

using namespace service_test;
using crater::v1::Study;
using google::protobuf::util::JsonStringToMessage;

using craterd::Ended;

class DashboardStudyTest : public ServiceTest {
 protected:
  void SetUp() override {
    ServiceTest::SetUp();
    daemon_ = std::make_unique<craterd::Daemon>(
        craterd::ParseConfig(ConfigText() + "dashboard { listen_address: \"127.0.0.1:0\" }\n",
                             data_dir_, fs::path(CRATER_BINARY_DIR) / "server"));
    daemon_->Start();
    Connect(daemon_->port());
    studies_ = crater::v1::StudyService::NewStub(channel_);
    http_ = std::make_unique<httplib::Client>("127.0.0.1", daemon_->dashboard_port());
  }

  void TearDown() override {
    daemon_.reset();
    for (int i = 0; i < 50 && SolverProcesses(data_dir_ / "jobs") > 0; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    ServiceTest::TearDown();
  }

  // The session cookie ("crater_session=...") the login form's POST sets for this token.
  std::string LogIn(const char* token) {
    const auto res = http_->Post("/api/login", httplib::Params{{"token", token}});
    EXPECT_TRUE(res && res->status == 303);
    const std::string cookie = res ? res->get_header_value("Set-Cookie") : "";
    return cookie.substr(0, cookie.find(';'));
  }

  // Status and body of a request with this cookie ("" = none) and extra headers.
  std::pair<int, std::string> Http(const std::string& method, const std::string& path,
                                   const std::string& cookie, httplib::Headers headers = {}) {
    if (!cookie.empty()) headers.emplace("Cookie", cookie);
    const auto res =
        method == "POST" ? http_->Post(path, headers, "", "text/plain") : http_->Get(path, headers);
    return res ? std::make_pair(res->status, res->body) : std::make_pair(-1, std::string());
  }

  int Status(const std::string& method, const std::string& path, const std::string& cookie) {
    return Http(method, path, cookie).first;
  }

  Study SubmitRunningStudy() {
    crater::v1::SubmitStudyRequest request;
    const std::string text = "{\"name\": \"dashboard routes\", \"base\": " + TinySpec() +
                             ", \"replicas\": {\"impact_points\": [{\"x\": 0}, {\"x\": 0.004}]}}";
    EXPECT_TRUE(JsonStringToMessage(text, request.mutable_study()).ok());
    Study study;
    const grpc::Status s = studies_->SubmitStudy(As(kAlice).get(), request, &study);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return study;
  }

  Study GrpcStudy(const std::string& id) {
    crater::v1::GetStudyRequest request;
    request.set_study_id(id);
    Study study;
    EXPECT_TRUE(studies_->GetStudy(As(kAlice).get(), request, &study).ok());
    return study;
  }

  // Polls GetStudy until the study has ended (or 5 minutes passed).
  Study WaitUntilEnded(const std::string& id) {
    Study study;
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::minutes(5);
    do {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      study = GrpcStudy(id);
    } while (!Ended(study.state()) && std::chrono::steady_clock::now() < give_up);
    return study;
  }

  std::unique_ptr<crater::v1::StudyService::Stub> studies_;
  std::unique_ptr<httplib::Client> http_;
};

TEST_F(DashboardStudyTest, StudyRoutesShowTheApisStudyToItsOwnerOnly) {
  const Study submitted = SubmitRunningStudy();
  const std::string id = submitted.id();
  const std::string alice = LogIn(kAlice), bob = LogIn(kBob), admin = LogIn(kAdmin);
  for (const std::string& path : {"/api/studies/" + id, "/api/studies/" + id + "/table"}) {
    EXPECT_EQ(Status("GET", path, ""), 401) << path << ": no session";
    EXPECT_EQ(Status("GET", path, "crater_session=" + std::string(64, 'f')), 401) << path;
    EXPECT_EQ(Status("GET", path, bob), 403) << path << ": another user's study";
    EXPECT_EQ(Status("GET", path, alice), 200) << path << ": the owner";
    EXPECT_EQ(Status("GET", path, admin), 200) << path << ": an admin";
  }
  EXPECT_EQ(Status("GET", "/api/studies/NOT-AN-ID", alice), 400);
  EXPECT_EQ(Status("GET", "/api/studies/0123456789ABCDEF/table", alice), 400);
  EXPECT_EQ(Status("GET", "/api/studies/0123456789abcdef", alice), 404);
  EXPECT_EQ(Status("GET", "/api/studies/0123456789abcdef/table", alice), 404);
  EXPECT_EQ(Status("GET", "/api/studies", ""), 401);
  EXPECT_NE(Http("GET", "/api/studies", alice).second.find(id), std::string::npos);
  EXPECT_NE(Http("GET", "/api/studies", admin).second.find(id), std::string::npos);
  EXPECT_EQ(Http("GET", "/api/studies", bob).second.find(id), std::string::npos)
      << "bob's list leaves alice's study out";
  // The pages answer as the JSON does.
  EXPECT_EQ(Status("GET", "/studies/" + id, ""), 303) << "no session: to the login form";
  EXPECT_EQ(Status("GET", "/studies/" + id, alice), 200);
  EXPECT_EQ(Status("GET", "/studies/" + id, bob), 403);
  EXPECT_EQ(Status("GET", "/studies/NOT-AN-ID", alice), 400);
  EXPECT_EQ(Status("GET", "/studies/0123456789abcdef", alice), 404);
  EXPECT_EQ(Status("GET", "/studies", alice), 200);

  Study shown;
  ASSERT_TRUE(JsonStringToMessage(Http("GET", "/api/studies/" + id, alice).second, &shown).ok());
  const Study grpc = GrpcStudy(id);
  EXPECT_EQ(shown.owner(), "alice");
  EXPECT_EQ(shown.members_total(), 2);
  ASSERT_EQ(shown.members_size(), grpc.members_size());
  for (int i = 0; i < shown.members_size(); ++i)
    EXPECT_EQ(shown.members(i).job_id(), grpc.members(i).job_id());
  // Not a check: stops the study's solvers before the data directory goes.
  crater::v1::CancelStudyRequest cancel;
  cancel.set_study_id(id);
  Study cancelled;
  EXPECT_TRUE(studies_->CancelStudy(As(kAlice).get(), cancel, &cancelled).ok());
  WaitUntilEnded(id);
}

TEST_F(DashboardStudyTest, OnlyTheOwnersPostCancelsAndTheTableIsGetStudyTables) {
  const std::string id = SubmitRunningStudy().id();
  const std::string alice = LogIn(kAlice), bob = LogIn(kBob);
  const std::string cancel = "/api/studies/" + id + "/cancel";
  EXPECT_EQ(Status("GET", cancel, alice), 404) << "cancel is not reachable by GET";
  EXPECT_EQ(Status("POST", cancel, ""), 401);
  EXPECT_EQ(Status("POST", cancel, bob), 403);
  EXPECT_EQ(Http("POST", cancel, alice, {{"Origin", "http://evil.example"}}).first, 403)
      << "a cross-origin POST is refused";
  EXPECT_EQ(Status("POST", "/api/studies/NOT-AN-ID/cancel", alice), 400);
  EXPECT_FALSE(Ended(GrpcStudy(id).state())) << "nothing above changed the study";

  const std::string h5 = "/api/studies/" + id + "/study.h5";
  EXPECT_EQ(Status("GET", h5, alice), 409) << "no study file before the study has ended";
  EXPECT_EQ(Status("GET", h5, bob), 403);
  EXPECT_EQ(Status("GET", h5, ""), 401);

  const auto [status, body] = Http("POST", cancel, alice);
  EXPECT_EQ(status, 200) << body;
  const Study study = WaitUntilEnded(id);
  EXPECT_EQ(study.state(), crater::v1::CANCELLED);
  EXPECT_EQ(study.reason(), "cancelled by alice");
  EXPECT_EQ(Status("POST", cancel, alice), 409) << "cancelling an ended study";
  // Ended: the dashboard's study.h5 is DownloadStudy's file, byte for byte.
  const auto [h5_status, h5_bytes] = Http("GET", h5, alice);
  ASSERT_EQ(h5_status, 200) << h5_bytes;
  EXPECT_EQ(h5_bytes.substr(0, 8), std::string("\x89HDF\r\n\x1a\n", 8)) << "an HDF5 file";
  crater::v1::DownloadStudyRequest download;
  download.set_study_id(id);
  auto context = As(kAlice);
  auto reader = studies_->DownloadStudy(context.get(), download);
  std::string grpc_bytes;
  for (crater::v1::ResultChunk chunk; reader->Read(&chunk);) grpc_bytes += chunk.data();
  ASSERT_TRUE(reader->Finish().ok());
  EXPECT_EQ(h5_bytes, grpc_bytes);

  crater::v1::GetStudyTableRequest request;
  request.set_study_id(id);
  crater::v1::StudyTable grpc_table, shown;
  ASSERT_TRUE(studies_->GetStudyTable(As(kAlice).get(), request, &grpc_table).ok());
  const auto [table_status, table_json] = Http("GET", "/api/studies/" + id + "/table", alice);
  ASSERT_EQ(table_status, 200);
  ASSERT_TRUE(JsonStringToMessage(table_json, &shown).ok()) << table_json;
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(shown, grpc_table))
      << shown.DebugString() << "\nvs\n"
      << grpc_table.DebugString();
}

}  // namespace
