// Turns any exception of the layers below into INTERNAL, so a store or file error fails the
// call, not the daemon: every RPC of the gRPC services runs its body through it.
#pragma once

#include <grpcpp/support/status.h>

#include <exception>
#include <functional>

namespace craterd {

inline grpc::Status Guarded(const std::function<grpc::Status()>& body) {
  try {
    return body();
  } catch (const std::exception& e) {
    return grpc::Status(grpc::StatusCode::INTERNAL, e.what());
  }
}

}  // namespace craterd
