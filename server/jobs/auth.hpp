// Who is calling: the bearer token of the call's "authorization" metadata ("Bearer <token>",
// the scheme in any case as RFC 7235 has it), looked up among the config's users. No token, a
// malformed header or an unknown token are all UNAUTHENTICATED.
#pragma once

#include <grpcpp/server_context.h>

#include <map>
#include <string>

#include "server/config/craterd_config.pb.h"

namespace craterd {

class Authenticator {
 public:
  explicit Authenticator(const crater::server::Config& config);

  // The calling user, or nullptr.
  const crater::server::User* Authenticate(const grpc::ServerContextBase& context) const;

 private:
  std::map<std::string, crater::server::User> users_by_token_;
};

// Owners may act on their own jobs; admins on every job.
bool MayAccess(const crater::server::User& user, const std::string& owner);

}  // namespace craterd
