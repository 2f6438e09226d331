#include "server/api/parse_failure_interceptor.hpp"

#include <string>

#include "crater/v1/service.grpc.pb.h"
#include "crater/v1/study.grpc.pb.h"

namespace craterd {
namespace {

using grpc::experimental::InterceptionHookPoints;

// The methods on gRPC's callback API (ImpactServiceImpl, StudyServiceImpl): registered ones, so
// an UNIMPLEMENTED without a message there comes from gRPC's handler, not from a missing method.
bool OnCallbackApi(const std::string& method) {
  return method ==
             "/" + std::string(crater::v1::ImpactService::service_full_name()) + "/WatchJob" ||
         method == "/" + std::string(crater::v1::StudyService::service_full_name()) + "/WatchStudy";
}

bool ParseFailure(const grpc::Status& status, bool callback_api) {
  if (!status.error_message().empty()) return false;
  return status.error_code() == grpc::StatusCode::INTERNAL ||
         (callback_api && status.error_code() == grpc::StatusCode::UNIMPLEMENTED);
}

class ParseFailureInterceptor final : public grpc::experimental::Interceptor {
 public:
  explicit ParseFailureInterceptor(std::string method)
      : method_(std::move(method)), callback_api_(OnCallbackApi(method_)) {}

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_STATUS)) {
      if (ParseFailure(methods->GetSendStatus(), callback_api_)) {
        methods->ModifySendStatus(grpc::Status(
            grpc::StatusCode::INVALID_ARGUMENT,
            "request: the " + method_ +
                " request could not be parsed; a string field (spec_json, job_id, request_id, ...) "
                "holding bytes that are not UTF-8 is the usual cause: proto3 strings must be "
                "UTF-8"));
      }
    }
    methods->Proceed();
  }

 private:
  std::string method_;
  bool callback_api_;
};

class ParseFailureFactory final : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  grpc::experimental::Interceptor* CreateServerInterceptor(
      grpc::experimental::ServerRpcInfo* info) override {
    return new ParseFailureInterceptor(info->method());
  }
};

}  // namespace

std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>>
ParseFailureInterceptors() {
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> factories;
  factories.push_back(std::make_unique<ParseFailureFactory>());
  return factories;
}

}  // namespace craterd
