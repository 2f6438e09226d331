// The answers every JSON route gives alike: a refusal with its reason, an uncached JSON body,
// the session check that answers 401 by itself, and a file streamed in pieces.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "server/dashboard/access.hpp"
#include "server/dashboard/http.hpp"

namespace craterd::dashboard {

// status with {"error": message}.
void Refuse(httplib::Response& res, int status, const std::string& message);
// 200 with body, never cached (it is live state).
void Json(httplib::Response& res, const std::string& body);
// The caller, or nullptr after answering 401.
const crater::server::User* Authenticated(const Access& access, const httplib::Request& req,
                                          httplib::Response& res);
// 200 with the file of `size` bytes streamed from disk in 1 MiB pieces (a 1 GB result never sits
// in memory), as `content_type`; with a non-empty `download_name`, an attachment of that name.
void StreamFile(httplib::Response& res, const std::filesystem::path& path, std::uintmax_t size,
                const std::string& content_type, const std::string& download_name);

}  // namespace craterd::dashboard
