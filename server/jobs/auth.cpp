#include "server/jobs/auth.hpp"

#include <algorithm>
#include <cctype>

namespace craterd {
namespace {

bool EqualsIgnoringCase(const std::string& a, const std::string& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

}  // namespace

Authenticator::Authenticator(const crater::server::Config& config) {
  for (const auto& user : config.users()) users_by_token_[user.token()] = user;
}

const crater::server::User* Authenticator::Authenticate(
    const grpc::ServerContextBase& context) const {
  const auto& metadata = context.client_metadata();
  const auto it = metadata.find("authorization");
  if (it == metadata.end()) return nullptr;
  const std::string value(it->second.data(), it->second.size());
  // RFC 7235 §2.1: the scheme is case-insensitive ("Bearer", "bearer", "BEARER").
  const auto space = value.find(' ');
  if (space == std::string::npos || !EqualsIgnoringCase(value.substr(0, space), "bearer"))
    return nullptr;
  const auto token = value.find_first_not_of(' ', space);
  if (token == std::string::npos) return nullptr;
  const auto user = users_by_token_.find(value.substr(token));
  return user == users_by_token_.end() ? nullptr : &user->second;
}

bool MayAccess(const crater::server::User& user, const std::string& owner) {
  return user.admin() || user.name() == owner;
}

}  // namespace craterd
