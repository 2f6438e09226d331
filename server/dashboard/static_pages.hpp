// The dashboard's pages, scripts and styles, read once at start from dashboard.static_dir (and
// Chart.js from Debian's libjs-chart.js) and served from memory. A request names a file only
// through this table, so no request path ever reaches the filesystem.
#pragma once

#include <filesystem>
#include <map>
#include <string>

namespace craterd::dashboard {

struct StaticFile {
  std::string content_type;
  std::string body;
};

class StaticPages {
 public:
  // Every regular file of dir whose name matches [a-z0-9_-]+\.(html|js|css|svg|png), and
  // chart_js as "chart.min.js". Throws std::runtime_error when dir or chart_js is unreadable.
  StaticPages(const std::filesystem::path& dir, const std::filesystem::path& chart_js);

  // The file of that name, or nullptr.
  const StaticFile* Find(const std::string& name) const;

 private:
  std::map<std::string, StaticFile> files_;
};

}  // namespace craterd::dashboard
