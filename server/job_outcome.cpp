#include "server/job_outcome.hpp"

#include <fstream>
#include <sstream>

#include <google/protobuf/util/json_util.h>

#include "crater/spec/event_log.hpp"

namespace craterd {
namespace {

using crater::v1::JobEvent;

std::string Trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return "";
  return s.substr(begin, s.find_last_not_of(" \t\r\n") - begin + 1);
}

std::string Describe(const ExitStatus& s) {
  if (!s.known) return "the solver ended while the daemon was down";
  if (s.signal != 0) return "crater-solve was killed by signal " + std::to_string(s.signal);
  switch (s.exit_code) {
    case 2: return "crater-solve refused the spec (exit code 2)";
    case 3: return "the run became numerically unstable (exit code 3)";
    default: return "crater-solve failed (exit code " + std::to_string(s.exit_code) + ")";
  }
}

std::optional<crater::v1::RunSummary> ReadSummary(const std::filesystem::path& path) {
  std::ifstream file(path);
  if (!file) return std::nullopt;
  std::ostringstream text;
  text << file.rdbuf();
  crater::v1::RunSummary summary;
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = true;  // a newer solver may report more
  if (!google::protobuf::util::JsonStringToMessage(text.str(), &summary, options).ok()) return std::nullopt;
  return summary;
}

bool HasSummary(const std::vector<JobEvent>& events) {
  for (const auto& e : events) {
    if (e.has_summary()) return true;
  }
  return false;
}

}  // namespace

std::string StderrTail(const std::filesystem::path& path, std::size_t max_chars) {
  std::ifstream file(path);
  std::string line;
  std::string own;  // the solver's own "crater-solve: ..." message
  std::vector<std::string> last;
  while (std::getline(file, line)) {
    line = Trim(line);
    if (line.empty()) continue;
    if (line.rfind("crater-solve:", 0) == 0) own = line;
    last.push_back(line);
    if (last.size() > 3) last.erase(last.begin());
  }
  std::string tail = own;
  if (tail.empty()) {
    for (const auto& l : last) tail += (tail.empty() ? "" : " | ") + l;
  }
  if (tail.size() > max_chars) tail = "..." + tail.substr(tail.size() - max_chars);
  return tail;
}

Outcome DecideOutcome(const EndedRun& run) {
  const std::vector<JobEvent> events = crater::read_event_log(run.events);
  Outcome out;
  if (!events.empty() && crater::is_terminal(events.back())) {
    out.state = events.back().state().state();
    out.reason = events.back().state().reason();
    return out;
  }
  if (!run.cancelled_by.empty()) {
    out.state = crater::v1::CANCELLED;
    out.reason = "cancelled by " + run.cancelled_by;
  } else if (run.status.ended_by_batch_system != crater::v1::JOB_STATE_UNSPECIFIED) {
    out.state = run.status.ended_by_batch_system;
    out.reason = run.status.batch_reason;
  } else if (run.status.known && run.status.exit_code == 0 && !run.bed_json.empty()) {
    std::error_code error;
    if (std::filesystem::exists(run.bed_json, error)) {
      out.state = crater::v1::SUCCEEDED;
    } else {
      out.reason = "crater-solve exited 0 without writing " + run.bed_json.filename().string();
    }
  } else if (run.status.known && run.status.exit_code == 0) {
    if (auto summary = ReadSummary(run.summary_json)) {
      out.state = crater::v1::SUCCEEDED;
      if (!HasSummary(events)) *out.to_append.emplace_back().mutable_summary() = *summary;
    } else {
      out.reason = "crater-solve exited 0 without writing summary.json";
    }
  } else {
    const std::string tail = StderrTail(run.stderr_path);
    out.reason = Describe(run.status) + (tail.empty() ? "" : ": " + tail);
  }
  out.to_append.push_back(crater::state_event(out.state, out.reason));
  return out;
}

}  // namespace craterd
