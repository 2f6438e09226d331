#include "server/dashboard/sessions.hpp"

#include <openssl/rand.h>

#include <stdexcept>

namespace craterd::dashboard {
namespace {

// 32 random bytes from OpenSSL's CSPRNG as hex: not guessable, safe in a cookie.
std::string NewSessionId() {
  unsigned char bytes[32];
  if (RAND_bytes(bytes, sizeof bytes) != 1)
    throw std::runtime_error("no random bytes for a session id");
  static const char kHex[] = "0123456789abcdef";
  std::string id;
  for (unsigned char b : bytes) {
    id += kHex[b >> 4];
    id += kHex[b & 15];
  }
  return id;
}

}  // namespace

Sessions::Sessions(const crater::server::Config& config, std::chrono::seconds lifetime)
    : lifetime_(lifetime) {
  for (const auto& user : config.users()) users_by_token_[user.token()] = user;
}

std::optional<std::string> Sessions::Login(const std::string& token) {
  const auto user = users_by_token_.find(token);
  if (user == users_by_token_.end()) return std::nullopt;
  const auto now = std::chrono::steady_clock::now();
  std::string id = NewSessionId();
  std::lock_guard lock(mutex_);
  DropExpired(now);
  sessions_[id] = Session{&user->second, now + lifetime_};
  return id;
}

const crater::server::User* Sessions::UserOf(const std::string& session_id) {
  const auto now = std::chrono::steady_clock::now();
  std::lock_guard lock(mutex_);
  const auto it = sessions_.find(session_id);
  if (it == sessions_.end()) return nullptr;
  if (it->second.expires <= now) {
    sessions_.erase(it);
    return nullptr;
  }
  return it->second.user;
}

void Sessions::Logout(const std::string& session_id) {
  std::lock_guard lock(mutex_);
  sessions_.erase(session_id);
}

// Called on login, so the map holds at most the sessions of one lifetime.
void Sessions::DropExpired(std::chrono::steady_clock::time_point now) {
  for (auto it = sessions_.begin(); it != sessions_.end();) {
    it = it->second.expires <= now ? sessions_.erase(it) : std::next(it);
  }
}

}  // namespace craterd::dashboard
