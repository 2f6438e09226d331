#include "server/dashboard/metrics.hpp"

#include <cstdio>

namespace craterd::dashboard {
namespace {

void Metric(std::string& out, const char* name, const char* type, const char* help) {
  out += std::string("# HELP ") + name + " " + help + "\n# TYPE " + name + " " + type + "\n";
}

std::string Number(double x) {
  char text[40];
  std::snprintf(text, sizeof text, "%.10g", x);
  return text;
}

}  // namespace

std::string MetricsText(const ServiceLog& log, const MetricGauges& gauges) {
  std::string out;
  Metric(out, "crater_jobs_queued", "gauge", "Jobs waiting to run (QUEUED).");
  out += "crater_jobs_queued " + Number(static_cast<double>(gauges.queued)) + "\n";
  Metric(out, "crater_jobs_running", "gauge", "Jobs whose solver runs (RUNNING).");
  out += "crater_jobs_running " + Number(static_cast<double>(gauges.running)) + "\n";
  Metric(out, "crater_particle_steps_per_second", "gauge",
         "Grains times steps per second of the running jobs, from their latest progress.");
  out += "crater_particle_steps_per_second " + Number(gauges.particle_steps_per_second) + "\n";
  Metric(out, "crater_jobs_submitted_total", "counter", "Jobs accepted since craterd started.");
  out += "crater_jobs_submitted_total " + Number(static_cast<double>(log.jobs_submitted())) + "\n";
  Metric(out, "crater_jobs_finished_total", "counter",
         "Jobs that ended since craterd started, by final state.");
  const auto finished = log.jobs_finished_by_state();
  for (const char* state : {"SUCCEEDED", "FAILED", "CANCELLED"}) {
    const auto it = finished.find(state);
    out += std::string("crater_jobs_finished_total{state=\"") + state + "\"} " +
           Number(it == finished.end() ? 0.0 : static_cast<double>(it->second)) + "\n";
  }
  Metric(out, "crater_events_relayed_total", "counter",
         "Job events sent to watchers (gRPC WatchJob and the dashboard's event streams).");
  out += "crater_events_relayed_total " + Number(static_cast<double>(gauges.events_relayed)) + "\n";
  Metric(out, "crater_watchers", "gauge", "Watch streams open now (WatchJob and event streams).");
  out += "crater_watchers " + Number(static_cast<double>(gauges.watchers)) + "\n";
  Metric(out, "crater_refusals_total", "counter",
         "Calls answered with an error, by gRPC status code (UNAUTHENTICATED: auth failures).");
  for (const auto& [code, n] : log.refusals_by_code()) {
    out += "crater_refusals_total{code=\"" + code + "\"} " + Number(static_cast<double>(n)) + "\n";
  }
  return out;
}

}  // namespace craterd::dashboard
