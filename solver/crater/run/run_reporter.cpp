#include "crater/run/run_reporter.hpp"

#include <cstdio>
#include <set>
#include <utility>

namespace crater {

void RunReporter::open_event_log(const std::filesystem::path& path) {
  if (comm_.is_root()) events_ = std::make_unique<EventLogWriter>(path);
}

void RunReporter::progress(const Progress& p) const {
  if (!comm_.is_root()) return;
  if (events_) events_->progress(p);
  std::printf("[%-6s] step %9lld  t = %8.5f s  wall %7.1f s", p.phase.c_str(),
              static_cast<long long>(p.step), p.simulated_time, p.wall_seconds);
  if (p.fraction_done >= 0.0) std::printf("  %5.1f %%", 100.0 * p.fraction_done);
  std::printf("  %s\n", p.message.c_str());
  std::fflush(stdout);
}

void RunReporter::state(v1::JobState state, const std::string& reason,
                        const std::string& phase) const {
  if (events_) events_->state(state, reason, phase);
}

void RunReporter::succeeded_with_result(const std::string& result_sha256) const {
  if (events_) events_->succeeded_with_result(result_sha256);
}

void RunReporter::summary(const RunResult& result) const {
  if (events_) events_->summary(result);
}

ImpactListener RunReporter::impact_listener(const StreamedSteps& logged) const {
  ImpactListener listener;
  listener.progress = [this, logged](const Progress& p) {
    if (p.step > logged.progress) progress(p);
  };
  if (events_) {
    EventLogWriter* events = events_.get();
    listener.kinematics = [events, logged](const KinematicsSeries& s, std::size_t first) {
      while (first < s.step.size() && s.step[first] <= logged.kinematics) ++first;
      events->kinematics(s, first);
    };
    listener.temperature = [events, logged](const TemperatureSlices& s, std::size_t frame) {
      if (s.step[frame] > logged.temperature) events->temperature(s, frame);
    };
  }
  return listener;
}

ProgressCallback RunReporter::progress_after(
    const std::optional<std::filesystem::path>& events) const {
  using Seen = std::set<std::pair<std::string, std::int64_t>>;
  auto seen = std::make_shared<Seen>();
  if (comm_.is_root() && events) {
    for_each_event(*events, [&seen](v1::JobEvent&& e) {
      if (e.has_progress()) seen->emplace(e.progress().phase(), e.progress().step());
    });
  }
  return [this, seen](const Progress& p) {
    if (!seen->count({p.phase, p.step})) progress(p);
  };
}

}  // namespace crater
