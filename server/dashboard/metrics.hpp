// GET /metrics on the dashboard's port: craterd's counters and gauges in Prometheus' text
// exposition format (version 0.0.4), without a login, as /healthz (they hold counts only, no
// job, user or spec). docs/operations.md lists them.
#pragma once

#include <cstdint>
#include <string>

#include "server/common/service_log.hpp"

namespace craterd::dashboard {

// What the store and the running jobs' logs say at the scrape.
struct MetricGauges {
  std::int64_t queued = 0;
  std::int64_t running = 0;
  double particle_steps_per_second = 0.0;  // summed over the running jobs' latest progress
  std::uint64_t events_relayed = 0;        // the event relay's counters
  std::int64_t watchers = 0;
};

std::string MetricsText(const ServiceLog& log, const MetricGauges& gauges);

}  // namespace craterd::dashboard
