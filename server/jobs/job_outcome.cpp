#include "server/jobs/job_outcome.hpp"

#include <cstring>
#include <fstream>
#include <regex>

#include "crater/spec/event_log.hpp"
#include "server/jobs/run_summary.hpp"

namespace craterd {
namespace {

using crater::v1::JobEvent;

std::string Trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return "";
  return s.substr(begin, s.find_last_not_of(" \t\r\n") - begin + 1);
}

// "signal 9 (SIGKILL)".
std::string SignalText(int signal) {
  const char* abbreviation = sigabbrev_np(signal);
  return "signal " + std::to_string(signal) +
         (abbreviation ? " (SIG" + std::string(abbreviation) + ")" : "");
}

// mpirun reports a rank that died of a signal in its banner ("mpirun noticed that process rank
// 1 with PID 4242 on node n exited on signal 9 (Killed).") and exits 128 + the signal.
std::optional<std::pair<int, int>> RankKilledBySignal(const std::filesystem::path& stderr_path) {
  static const std::regex kBanner(
      R"(process rank (\d+) with PID \d+ on node \S+ exited on signal (\d+))");
  std::ifstream file(stderr_path);
  for (std::string line; std::getline(file, line);) {
    std::smatch match;
    if (std::regex_search(line, match, kBanner))
      return std::pair{std::stoi(match[1]), std::stoi(match[2])};
  }
  return std::nullopt;
}

std::string Describe(const ExitStatus& s) {
  if (!s.known) return "the solver ended while the daemon was down";
  if (s.signal != 0) return "crater-solve was killed by " + SignalText(s.signal);
  switch (s.exit_code) {
    case 2:
      return "crater-solve refused the spec (exit code 2)";
    case 3:
      return "the run became numerically unstable (exit code 3)";
    default:
      return "crater-solve failed (exit code " + std::to_string(s.exit_code) + ")";
  }
}

// What DecideOutcome needs of a log, read in bounded chunks (a log may be hundreds of MB).
struct LogEnd {
  std::optional<JobEvent> last;
  bool has_summary = false;
};

LogEnd ScanLog(const std::filesystem::path& path) {
  LogEnd end;
  crater::for_each_event(path, [&](JobEvent&& e) {
    end.has_summary = end.has_summary || e.has_summary();
    end.last = std::move(e);
  });
  return end;
}

// Why a solver that wrote no terminal event failed. A death by signal is said so, with only the
// solver's own last words: mpirun's banner stays in the job's stderr file.
std::string FailureReason(const EndedRun& run) {
  const ExitStatus& s = run.status;
  const auto rank = RankKilledBySignal(run.stderr_path);
  const bool by_signal = s.signal != 0 || rank.has_value();
  const std::string tail = by_signal ? OwnMessage(run.stderr_path) : StderrTail(run.stderr_path);
  std::string reason = Describe(s);
  if (rank && s.signal == 0) {
    reason = "crater-solve rank " + std::to_string(rank->first) + " was killed by " +
             SignalText(rank->second);
  }
  return reason + (tail.empty() ? "" : ": " + tail);
}

}  // namespace

std::string OwnMessage(const std::filesystem::path& path) {
  std::ifstream file(path);
  std::string own;
  for (std::string line; std::getline(file, line);) {
    line = Trim(line);
    if (line.rfind("crater-solve:", 0) == 0) own = line;
  }
  return own.size() > 600 ? own.substr(0, 600) + "..." : own;
}

std::string StderrTail(const std::filesystem::path& path, std::size_t max_chars) {
  std::ifstream file(path);
  std::string line;
  std::string own;  // the solver's own "crater-solve: ..." message
  std::vector<std::string> last;
  while (std::getline(file, line)) {
    line = Trim(line);
    if (line.empty()) continue;
    // The solver's own words, or the Slurm job script's (slurm_launcher.cpp) when it did not run.
    if (line.rfind("crater-solve:", 0) == 0 || line.rfind("slurm-job.sh:", 0) == 0) own = line;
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
  const LogEnd log = ScanLog(run.events);
  Outcome out;
  if (log.last && crater::is_terminal(*log.last)) {
    out.state = log.last->state().state();
    out.reason = log.last->state().reason();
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
    if (auto summary = ReadRunSummary(run.summary_json)) {
      out.state = crater::v1::SUCCEEDED;
      if (!log.has_summary) *out.to_append.emplace_back().mutable_summary() = *summary;
    } else {
      out.reason = "crater-solve exited 0 without writing summary.json";
    }
  } else {
    out.reason = FailureReason(run);
  }
  out.to_append.push_back(crater::state_event(out.state, out.reason));
  return out;
}

}  // namespace craterd
