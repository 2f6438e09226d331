// A simple fair share between owners for the scheduler's queue, so that the members of one
// user's study (queued together, possibly hundreds) do not starve other users' jobs: the next job
// comes from the owner with the fewest jobs launched now, ties going to the owner whose last
// start is longest ago (never started: first); each owner's own jobs stay oldest first.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "crater/v1/service.pb.h"

namespace craterd {

// Indices into `queued` (oldest first) in the order the scheduler should try them.
// last_start: a counter value per owner, larger = more recent; absent = never.
std::vector<std::size_t> FairShareOrder(const std::vector<crater::v1::Job>& queued,
                                        const std::map<std::string, int>& launched,
                                        const std::map<std::string, std::uint64_t>& last_start);

}  // namespace craterd
