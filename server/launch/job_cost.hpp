// A job's wall-time limit for a batch queue: an upper bound of its run time from the spec
// (grains × time steps ÷ a measured throughput) plus a margin, within the operator's maximum.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "crater/run_plan.hpp"

namespace craterd {

struct TimeLimitPolicy {
  int default_minutes = 60;  // without an estimate; the margin on top of one
  int max_minutes = 24 * 60;
  double particle_steps_per_second = 0;  // of one job at its ranks; 0 = no estimates
};

// Grain-steps the solver runs at most: (max_settle_time + 2 relax_time when it prepares the
// bed) + stop.max_time, over the time step of the plan (the solver's own choice, so the estimate
// follows any change to it), times the grains inserted.
double MaxParticleSteps(const crater::RunPlan& plan, bool prepares_bed, bool bed_only);
// The same from the spec's text; nullopt when the spec cannot be read or resolved.
std::optional<double> MaxParticleSteps(const std::string& spec_json, bool prepares_bed,
                                       bool bed_only);

// default_minutes + the estimate in minutes (rounded up), or default_minutes alone without a
// throughput or an estimate; at most max_minutes.
int TimeLimitMinutes(const TimeLimitPolicy& policy, std::optional<double> particle_steps);

}  // namespace craterd
