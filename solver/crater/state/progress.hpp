// Progress reports from a running phase; crater-solve prints them (the service will log them).
#pragma once

#include <cstdint>
#include <functional>
#include <string>

namespace crater {

struct Progress {
  std::string phase;  // "insert", "settle", "relax", "trim", "stiffen", "impact"
  std::int64_t step = 0;
  double simulated_time = 0.0;  // s within the phase
  double wall_seconds = 0.0;
  double fraction_done = -1.0;  // estimate in [0, 1], or −1 when unknown
  std::string message;
};

using ProgressCallback = std::function<void(const Progress&)>;

}  // namespace crater
