// The answers every JSON route gives alike: a refusal with its reason, an uncached JSON body,
// and the session check that answers 401 by itself.
#pragma once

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

}  // namespace craterd::dashboard
