#include "server/auth.hpp"

namespace craterd {

Authenticator::Authenticator(const crater::server::Config& config) {
  for (const auto& user : config.users()) users_by_token_[user.token()] = user;
}

const crater::server::User* Authenticator::Authenticate(const grpc::ServerContext& context) const {
  const auto& metadata = context.client_metadata();
  const auto it = metadata.find("authorization");
  if (it == metadata.end()) return nullptr;
  const std::string value(it->second.data(), it->second.size());
  static const std::string kScheme = "Bearer ";
  if (value.size() <= kScheme.size() || value.compare(0, kScheme.size(), kScheme) != 0) return nullptr;
  const auto user = users_by_token_.find(value.substr(kScheme.size()));
  return user == users_by_token_.end() ? nullptr : &user->second;
}

bool MayAccess(const crater::server::User& user, const std::string& owner) {
  return user.admin() || user.name() == owner;
}

}  // namespace craterd
