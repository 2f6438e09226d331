#include "session.hpp"

#include <google/protobuf/util/json_util.h>

#include <fstream>
#include <sstream>

namespace crater_cli {
namespace {

// What the messages of check() name: the last Session's server, and whether it has a token.
std::string g_server = "127.0.0.1:50151";
bool g_has_token = false;

constexpr const char* kTokenHint =
    "set CRATER_TOKEN, pass --token TOKEN, or put \"token\" in ~/.config/crater/client.json "
    "(the service's operator gives out tokens)";

std::shared_ptr<grpc::ChannelCredentials> credentials_for(const Connection& c) {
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
  if (code == 7) throw CliError{code, unreachable_message(status)};
  if (code == 4) {
    throw CliError{code, g_has_token ? status.error_message() +
                                           " (check the token: " + std::string(kTokenHint) + ")"
                                     : "no token given: " + std::string(kTokenHint)};
  }
  throw CliError{code, status.error_message()};
}

std::string unreachable_message(const grpc::Status& status) {
  std::string message = "cannot reach craterd at " + g_server +
                        " \u2014 is it running? Start it with `craterd --config FILE` "
                        "(docs/operations.md), or name another server with --server or "
                        "CRATER_SERVER";
  const std::string& detail = status.error_message();
  if (status.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED) {
    message = "craterd at " + g_server + " did not answer in time (is it overloaded or stuck?)";
  } else if (detail.find("Connection refused") == std::string::npos && !detail.empty()) {
    // Something else than nobody listening (a TLS mismatch, a name that does not resolve):
    // keep gRPC's words after the advice.
    message += " (gRPC: " + detail + ")";
  }
  return message;
}

std::string to_json(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.always_print_primitive_fields = true;
  options.preserve_proto_field_names = true;
  std::string json;
  if (!google::protobuf::util::MessageToJsonString(message, &json, options).ok()) {
    throw CliError{1, "cannot print a " + message.GetTypeName() + " as JSON"};
  }
  return json;
}

Session::Session(const Connection& connection)
    : channel_(grpc::CreateChannel(connection.server, credentials_for(connection))),
      stub_(crater::v1::ImpactService::NewStub(channel_)),
      token_(connection.token) {
  g_server = connection.server;
  g_has_token = !connection.token.empty();
}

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
