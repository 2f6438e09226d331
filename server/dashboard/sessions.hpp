// Browser logins: a token of the config's users (the gRPC bearer tokens) is exchanged once for a
// random session id, which the browser keeps in an HttpOnly, SameSite=Strict cookie. Scripts
// never see the token or the session id, and other sites cannot send the cookie. Sessions live
// in memory: a daemon restart logs everyone out, which costs one login.
#pragma once

#include <chrono>
#include <map>
#include <mutex>
#include <optional>
#include <string>

#include "server/config/craterd_config.pb.h"

namespace craterd::dashboard {

class Sessions {
 public:
  Sessions(const crater::server::Config& config, std::chrono::seconds lifetime);

  // A new session id for the user holding token, or nullopt for an unknown token.
  std::optional<std::string> Login(const std::string& token);
  // The user of a live session, or nullptr (unknown or expired id).
  const crater::server::User* UserOf(const std::string& session_id);
  void Logout(const std::string& session_id);

  std::chrono::seconds lifetime() const { return lifetime_; }

 private:
  struct Session {
    const crater::server::User* user;
    std::chrono::steady_clock::time_point expires;
  };
  void DropExpired(std::chrono::steady_clock::time_point now);

  std::map<std::string, crater::server::User> users_by_token_;
  std::chrono::seconds lifetime_;
  std::mutex mutex_;
  std::map<std::string, Session> sessions_;
};

}  // namespace craterd::dashboard
