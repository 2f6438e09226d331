#include "server/dashboard/responses.hpp"

#include "server/dashboard/views.hpp"

namespace craterd::dashboard {

void Refuse(httplib::Response& res, int status, const std::string& message) {
  res.status = status;
  res.set_content(ErrorJson(message), "application/json");
}

void Json(httplib::Response& res, const std::string& body) {
  res.set_header("Cache-Control", "no-store");
  res.set_content(body, "application/json");
}

const crater::server::User* Authenticated(const Access& access, const httplib::Request& req,
                                          httplib::Response& res) {
  const crater::server::User* user = access.Caller(req);
  if (!user) Refuse(res, 401, "log in first: no valid session");
  return user;
}

}  // namespace craterd::dashboard
