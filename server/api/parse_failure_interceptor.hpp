// gRPC parses a request before the service sees it. When that fails (typically a proto3
// string field such as spec_json holding bytes that are not UTF-8), the C++ server answers
// INTERNAL with an empty message, which reads like a crash. This interceptor rewrites exactly
// that answer (the service itself never sends INTERNAL without a message) into
// INVALID_ARGUMENT that names the request and the likely cause.
#pragma once

#include <grpcpp/support/server_interceptor.h>

#include <memory>
#include <vector>

namespace craterd {

std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>>
ParseFailureInterceptors();

}  // namespace craterd
