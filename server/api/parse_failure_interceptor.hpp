// gRPC parses a request before the service sees it. When that fails (typically a proto3
// string field such as spec_json holding bytes that are not UTF-8), the C++ server answers
// INTERNAL with an empty message, which reads like a crash; on the methods of the callback API
// (the watches) gRPC 1.51's handler drops the parse error and answers UNIMPLEMENTED with an
// empty message instead. This interceptor rewrites exactly those answers (the services never
// send either without a message) into INVALID_ARGUMENT that names the request and the likely
// cause, the same for every method.
#pragma once

#include <grpcpp/support/server_interceptor.h>

#include <memory>
#include <vector>

namespace craterd {

std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>>
ParseFailureInterceptors();

}  // namespace craterd
