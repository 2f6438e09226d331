#include "session.hpp"

#include <fstream>
#include <sstream>

namespace crater_cli {
namespace {

std::shared_ptr<grpc::ChannelCredentials> CredentialsFor(const Connection& c) {
  if (!c.tls && c.ca_file.empty()) return grpc::InsecureChannelCredentials();
  grpc::SslCredentialsOptions options;
  if (!c.ca_file.empty()) {
    std::ifstream in(c.ca_file);
    if (!in) throw CliError{2, "--ca: cannot read " + c.ca_file};
    std::stringstream pem;
    pem << in.rdbuf();
    options.pem_root_certs = pem.str();
  }
  return grpc::SslCredentials(options);
}

}  // namespace

int exit_code_of(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::INVALID_ARGUMENT:
    case grpc::StatusCode::ALREADY_EXISTS:
    case grpc::StatusCode::FAILED_PRECONDITION:
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
    case grpc::StatusCode::OUT_OF_RANGE:
      return 3;
    case grpc::StatusCode::UNAUTHENTICATED:
      return 4;
    case grpc::StatusCode::NOT_FOUND:
      return 5;
    case grpc::StatusCode::PERMISSION_DENIED:
      return 6;
    case grpc::StatusCode::UNAVAILABLE:
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return 7;
    default:
      return 1;
  }
}

void check(const grpc::Status& status) {
  if (status.ok()) return;
  const int code = exit_code_of(status.error_code());
  throw CliError{
      code, code == 7 ? "server unreachable: " + status.error_message() : status.error_message()};
}

Session::Session(const Connection& connection)
    : channel_(grpc::CreateChannel(connection.server, CredentialsFor(connection))),
      stub_(crater::v1::ImpactService::NewStub(channel_)),
      token_(connection.token) {}

std::unique_ptr<grpc::ClientContext> Session::stream_context() const {
  auto c = std::make_unique<grpc::ClientContext>();
  if (!token_.empty()) c->AddMetadata("authorization", "Bearer " + token_);
  return c;
}

std::unique_ptr<grpc::ClientContext> Session::context() const {
  auto c = stream_context();
  c->set_deadline(std::chrono::system_clock::now() + std::chrono::minutes(2));
  return c;
}

}  // namespace crater_cli
