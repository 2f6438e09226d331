// One connection to craterd: the channel (plaintext, or TLS with the system's roots or a given
// CA file) and the bearer token every call carries.
#pragma once

#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>

#include "crater/v1/service.grpc.pb.h"

namespace crater_cli {

struct CliError {
  int code;
  std::string message;
};

// Exit codes (for scripts): 0 ok, 2 usage, 3 invalid input, 4 not authenticated, 5 no such job,
// 6 not allowed, 7 server unreachable, 8 the job FAILED, 9 the job was CANCELLED, 1 other.
int exit_code_of(grpc::StatusCode code);
// Throws CliError with the status's exit code and the server's message; for an unreachable
// server and a refused token, what to do about it instead of gRPC's words.
void check(const grpc::Status& status);
// "cannot reach craterd at ADDRESS — is it running? ..." for an UNAVAILABLE status.
std::string unreachable_message(const grpc::Status& status);
// A message as one line of JSON: proto field names, fields at their defaults included (so that
// scripts always find the same keys).
std::string to_json(const google::protobuf::Message& message);

struct Connection {
  std::string server;
  std::string token;
  bool tls = false;
  std::string ca_file;  // PEM roots; implies tls. Empty with tls: the system's roots.
};

class Session {
 public:
  explicit Session(const Connection& connection);

  // For unary calls: with a deadline, so a server that never answers reads as unreachable.
  std::unique_ptr<grpc::ClientContext> context() const;
  // For streams (watch, download), which last as long as the job or the file.
  std::unique_ptr<grpc::ClientContext> stream_context() const;
  crater::v1::ImpactService::Stub& stub() { return *stub_; }
  // For the other services on the same connection (crater study).
  const std::shared_ptr<grpc::Channel>& channel() const { return channel_; }
  const std::string& token() const { return token_; }

 private:
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<crater::v1::ImpactService::Stub> stub_;
  std::string token_;
};

}  // namespace crater_cli
