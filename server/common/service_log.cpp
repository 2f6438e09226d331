#include "server/common/service_log.hpp"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <stdexcept>

namespace craterd {
namespace {

std::string NowRfc3339() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t seconds = std::chrono::system_clock::to_time_t(now);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()) %
                  std::chrono::milliseconds(1000);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[40];
  const std::size_t n = std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &utc);
  std::snprintf(text + n, sizeof text - n, ".%03dZ", static_cast<int>(ms.count()));
  return text;
}

}  // namespace

ServiceLog::~ServiceLog() {
  if (owns_file_ && file_) std::fclose(file_);
}

void ServiceLog::Open(const std::string& path) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (owns_file_ && file_) std::fclose(file_);
  file_ = nullptr, owns_file_ = false;
  if (path.empty()) return;
  if (path == "-") {
    file_ = stderr;
    return;
  }
  file_ = std::fopen(path.c_str(), "a");
  if (!file_) {
    throw std::runtime_error("log_file: cannot open " + path +
                             " for appending: " + std::strerror(errno));
  }
  owns_file_ = true;
}

std::string ServiceLog::Quote(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (u < 0x20 || u == 0x7f) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\u%04x", u);
      out += escaped;
    } else {
      out += c;  // UTF-8 passes through (invalid bytes too: a reader may replace them)
    }
  }
  return out + "\"";
}

void ServiceLog::Write(const std::string& event, const Fields& fields) {
  std::string line = "{\"time\": " + Quote(NowRfc3339()) + ", \"event\": " + Quote(event);
  for (const auto& [name, value] : fields) line += ", " + Quote(name) + ": " + value;
  line += "}\n";
  std::lock_guard<std::mutex> lock(mutex_);
  if (!file_) return;
  std::fwrite(line.data(), 1, line.size(), file_);
  std::fflush(file_);
}

void ServiceLog::JobTransition(const std::string& job_id, const std::string& owner,
                               const std::string& kind, const std::string& from,
                               const std::string& to, const std::string& reason) {
  if (from.empty()) ++jobs_submitted_;
  if (to == "SUCCEEDED" || to == "FAILED" || to == "CANCELLED") {
    std::lock_guard<std::mutex> lock(mutex_);
    ++finished_[to];
  }
  Fields fields = {{"job", Quote(job_id)},
                   {"owner", Quote(owner)},
                   {"kind", Quote(kind)},
                   {"from", Quote(from)},
                   {"to", Quote(to)}};
  if (!reason.empty()) fields.emplace_back("reason", Quote(reason));
  Write("job", fields);
}

void ServiceLog::StudyTransition(const std::string& study_id, const std::string& owner,
                                 const std::string& from, const std::string& to,
                                 const std::string& reason) {
  Fields fields = {{"study", Quote(study_id)},
                   {"owner", Quote(owner)},
                   {"from", Quote(from)},
                   {"to", Quote(to)}};
  if (!reason.empty()) fields.emplace_back("reason", Quote(reason));
  Write("study", fields);
}

void ServiceLog::CallRefused(const std::string& method, const std::string& code,
                             const std::string& message, const std::string& peer) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++refusals_[code];
  }
  Write(code == "UNAUTHENTICATED" ? "auth_failure" : "refusal", {{"method", Quote(method)},
                                                                 {"code", Quote(code)},
                                                                 {"message", Quote(message)},
                                                                 {"peer", Quote(peer)}});
}

std::map<std::string, std::uint64_t> ServiceLog::refusals_by_code() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return refusals_;
}

std::map<std::string, std::uint64_t> ServiceLog::jobs_finished_by_state() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return finished_;
}

}  // namespace craterd
