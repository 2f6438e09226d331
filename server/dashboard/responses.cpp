#include "server/dashboard/responses.hpp"

#include <algorithm>
#include <fstream>
#include <memory>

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

void StreamFile(httplib::Response& res, const std::filesystem::path& path, std::uintmax_t size,
                const std::string& content_type, const std::string& download_name) {
  auto file = std::make_shared<std::ifstream>(path, std::ios::binary);
  if (!download_name.empty())
    res.set_header("Content-Disposition", "attachment; filename=\"" + download_name + "\"");
  res.set_content_provider(static_cast<std::size_t>(size), content_type,
                           [file](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
                             std::string buffer(std::min<std::size_t>(length, 1u << 20), '\0');
                             file->seekg(static_cast<std::streamoff>(offset));
                             file->read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
                             const auto n = static_cast<std::size_t>(file->gcount());
                             return n > 0 && sink.write(buffer.data(), n);
                           });
}

}  // namespace craterd::dashboard
