// What an independent client found at craterd's door (issue 12), over a real loopback server:
// specs the solver could only fail are refused at submit, every refusal starts with its field,
// bytes that are not UTF-8 get an answer that says so, and the Bearer scheme is matched in any
// case. No solver runs in these tests: every submission is refused.
#include <regex>

#include "crater/v1/study.grpc.pb.h"
#include "service_test_support.hpp"

namespace {

using namespace service_test;

class ServiceAdmissionTest : public ServiceTest {
 protected:
  // Submits, expects INVALID_ARGUMENT and returns the message.
  std::string Refusal(const std::string& spec) {
    Job job;
    const grpc::Status status = Submit(kAlice, spec, &job);
    EXPECT_EQ(status.error_code(), StatusCode::INVALID_ARGUMENT) << status.error_message();
    return status.error_message();
  }

  int ListedJobs() {
    crater::v1::ListJobsResponse listed;
    EXPECT_TRUE(stub_->ListJobs(As(kAdmin).get(), crater::v1::ListJobsRequest(), &listed).ok());
    return listed.jobs_size();
  }
};

TEST_F(ServiceAdmissionTest, AProjectileWithoutMaterialIsRefusedAtSubmit) {
  StartDaemon();
  const std::string message = Refusal(
      TinySpec([](crater::v1::SceneSpec& s) { s.mutable_materials()->clear_projectile(); }));
  EXPECT_EQ(message.rfind("materials.projectile: required", 0), 0u) << message;
  EXPECT_EQ(ListedJobs(), 0);
}

// drop_height 1e4, impact_speed 999 and a grain modulus of 1e3 Pa used to pass admission,
// prepare a bed and blow up at step 1-5 of the impact.
TEST_F(ServiceAdmissionTest, ImpactsTheSceneCannotResolveAreRefusedAtSubmit) {
  StartDaemon();
  const std::string high =
      Refusal(TinySpec([](auto& s) { s.mutable_projectile()->set_drop_height(1e4); }));
  EXPECT_EQ(high.rfind("projectile.drop_height: 10000 m", 0), 0u) << high;
  EXPECT_TRUE(std::regex_search(high, std::regex(R"(at most [0-9.]+ m \(V_p at most [0-9.]+ m/s)")))
      << high;
  const std::string fast =
      Refusal(TinySpec([](auto& s) { s.mutable_projectile()->set_impact_speed(999); }));
  EXPECT_EQ(fast.rfind("projectile.impact_speed: 999 m/s", 0), 0u) << fast;
  const std::string soft = Refusal(
      TinySpec([](auto& s) { s.mutable_materials()->mutable_grain()->set_youngs_modulus(1e3); }));
  EXPECT_EQ(soft.rfind("materials.grain.youngs_modulus: 1000 Pa is too soft", 0), 0u) << soft;
  EXPECT_TRUE(std::regex_search(soft, std::regex(R"(at least [0-9.e+]+ Pa)"))) << soft;
  EXPECT_EQ(ListedJobs(), 0) << "no job, no bed for a refused impact";
  EXPECT_FALSE(fs::exists(data_dir_ / "beds") && !fs::is_empty(data_dir_ / "beds"));
}

// service.proto: "a message that starts with the field", as the user wrote it within the spec
// (no "spec_json." before it). Each of these used to start "spec_json.spec: (name):" or
// "spec_json: spec: ...", or was accepted (duplicates, "yes").
TEST_F(ServiceAdmissionTest, EveryRefusalStartsWithItsField) {
  StartDaemon();
  const std::string tiny = TinySpec();
  const auto with = [&](const std::string& extra) { return "{" + extra + ", " + tiny.substr(1); };
  const std::pair<std::string, std::string> cases[] = {
      {R"({"name": 123})", "name: must be a string, got 123"},
      {with(R"("name": "a", "name": "b")"), "name: given twice"},
      {with(R"("bed": {"trim": "yes"})"), "bed.trim: must be true or false, got \"yes\""},
      {with(R"("dropHeight": 1)"), "dropHeight: unknown field"},
      {with(R"("projectile": {"diamter": 0.01})"),
       "projectile.diamter: unknown field (did you mean diameter?)"},
      {with(R"("projectile": {"drop_heigth": 0.1})"),
       "projectile.drop_heigth: unknown field (did you mean drop_height?)"},
      {with(R"("bed": {"seed": -1})"), "bed.seed: must be a non-negative integer"},
      {with(R"("total_count": 1.5)"), "total_count: must be an integer"},
      {"{ not json", "spec_json: not valid JSON at line 1, column 3"},
  };
  const std::regex starts_with_field(
      R"(^(spec_json|[A-Za-z_]+(\[\d+\])?(\.[A-Za-z_]+(\[\d+\])?)*): )");
  for (const auto& [spec, expected] : cases) {
    const std::string message = Refusal(spec);
    EXPECT_EQ(message.rfind(expected, 0), 0u) << spec << "\n -> " << message;
    EXPECT_TRUE(std::regex_search(message, starts_with_field)) << message;
  }
}

// gRPC's own parser refuses a request whose string field is not UTF-8 before the service sees
// it; craterd's interceptor turns its bare INTERNAL into INVALID_ARGUMENT that says why.
TEST_F(ServiceAdmissionTest, BytesThatAreNotUtf8GetAnAnswerThatSaysSo) {
  StartDaemon();
  grpc::GenericStub generic(channel_);
  crater::v1::SubmitImpactRequest request;
  request.set_spec_json("{\"name\": \"caf\xff\"}");
  std::string wire;
  ASSERT_TRUE(request.SerializePartialToString(&wire));  // no UTF-8 check when serializing partial
  grpc::Slice slice(wire);
  grpc::ByteBuffer bytes(&slice, 1), response;
  auto context = As(kAlice);
  std::promise<grpc::Status> done;
  generic.UnaryCall(context.get(), "/crater.v1.ImpactService/SubmitImpact", grpc::StubOptions(),
                    &bytes, &response, [&](grpc::Status s) { done.set_value(s); });
  const grpc::Status status = done.get_future().get();
  EXPECT_EQ(status.error_code(), StatusCode::INVALID_ARGUMENT) << status.error_message();
  EXPECT_NE(status.error_message().find("UTF-8"), std::string::npos) << status.error_message();
  EXPECT_TRUE(Serving());
}

// The watches run on gRPC's callback API, whose handler answers such a request UNIMPLEMENTED
// without a message; they answer it as every other method does.
TEST_F(ServiceAdmissionTest, WatchesWhoseRequestIsNotUtf8GetTheSameAnswer) {
  StartDaemon();
  const auto expect_refused = [](const grpc::Status& s) {
    EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT) << s.error_message();
    EXPECT_NE(s.error_message().find("UTF-8"), std::string::npos) << s.error_message();
  };
  crater::v1::WatchJobRequest watch_job;
  watch_job.set_job_id("caf\xff");  // the client only logs it; the daemon cannot parse it
  auto job_context = As(kAlice);
  auto job_reader = stub_->WatchJob(job_context.get(), watch_job);
  crater::v1::WatchJobResponse job_response;
  EXPECT_FALSE(job_reader->Read(&job_response));
  expect_refused(job_reader->Finish());

  auto studies = crater::v1::StudyService::NewStub(channel_);
  crater::v1::WatchStudyRequest watch_study;
  watch_study.set_study_id("caf\xff");
  auto study_context = As(kAlice);
  auto study_reader = studies->WatchStudy(study_context.get(), watch_study);
  crater::v1::WatchStudyResponse study_response;
  EXPECT_FALSE(study_reader->Read(&study_response));
  expect_refused(study_reader->Finish());
  EXPECT_TRUE(Serving());
}

// RFC 7235: the auth scheme is case-insensitive.
TEST_F(ServiceAdmissionTest, TheBearerSchemeIsMatchedInAnyCase) {
  StartDaemon();
  for (const std::string scheme : {"Bearer", "bearer", "BEARER", "bEaReR"}) {
    grpc::ClientContext context;
    context.AddMetadata("authorization", scheme + " " + kAlice);
    crater::v1::ListJobsResponse listed;
    const grpc::Status status = stub_->ListJobs(&context, crater::v1::ListJobsRequest(), &listed);
    EXPECT_TRUE(status.ok()) << scheme << ": " << status.error_message();
  }
  for (const std::string& header :
       {std::string("Basic ") + kAlice, std::string("Bearer"), std::string(kAlice)}) {
    grpc::ClientContext context;
    context.AddMetadata("authorization", header);
    crater::v1::ListJobsResponse listed;
    EXPECT_EQ(stub_->ListJobs(&context, crater::v1::ListJobsRequest(), &listed).error_code(),
              StatusCode::UNAUTHENTICATED)
        << header;
  }
}

}  // namespace
