// Logs and counts every gRPC call craterd answers with an error (ServiceLog::CallRefused): the
// refusals (INVALID_ARGUMENT, PERMISSION_DENIED, RESOURCE_EXHAUSTED, NOT_FOUND, ...) and the
// authentication failures, with the method, the code, the message and the caller's address,
// after ParseFailureInterceptors has worded its answer. A client that went away (CANCELLED,
// e.g. a watcher closing its stream) is not logged.
#pragma once

#include <grpcpp/support/server_interceptor.h>

#include <memory>

#include "server/common/service_log.hpp"

namespace craterd {

std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> CallLogInterceptor(
    ServiceLog& log);

}  // namespace craterd
