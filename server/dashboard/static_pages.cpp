#include "server/dashboard/static_pages.hpp"

#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace craterd::dashboard {
namespace {

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw std::runtime_error("dashboard: cannot read " + path.string());
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

std::string ContentType(const std::string& extension) {
  if (extension == ".html") return "text/html; charset=utf-8";
  if (extension == ".js") return "text/javascript; charset=utf-8";
  if (extension == ".css") return "text/css; charset=utf-8";
  if (extension == ".svg") return "image/svg+xml";
  return "image/png";
}

}  // namespace

StaticPages::StaticPages(const fs::path& dir, const fs::path& chart_js) {
  static const std::regex kName("[a-z0-9_-]+\\.(html|js|css|svg|png)");
  std::error_code error;
  if (!fs::is_directory(dir, error)) {
    throw std::runtime_error("dashboard: static_dir " + dir.string() + " is not a directory");
  }
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_regular_file() || !std::regex_match(name, kName)) continue;
    files_[name] =
        StaticFile{ContentType(entry.path().extension().string()), ReadAll(entry.path())};
  }
  files_["chart.min.js"] = StaticFile{ContentType(".js"), ReadAll(chart_js)};
}

const StaticFile* StaticPages::Find(const std::string& name) const {
  const auto it = files_.find(name);
  return it == files_.end() ? nullptr : &it->second;
}

}  // namespace craterd::dashboard
