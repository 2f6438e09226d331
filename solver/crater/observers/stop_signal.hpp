// A clean stop on SIGTERM or SIGINT (a cancelled job): the handler only sets a flag; the long
// loops (settling, relaxation, impact) poll it between steps, all ranks agree on it with one
// reduction, and the run ends by throwing RunStopped, leaving no half-written result.
#pragma once

#include <stdexcept>

#include "crater/parallel/communicator.hpp"

namespace crater {

class RunStopped : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Makes SIGTERM and SIGINT request a stop instead of killing the process.
void install_stop_signal_handlers();

// Collective: true on every rank once any rank has received a stop signal.
bool stop_requested(const Communicator& comm);

// Throws RunStopped (on every rank) if a stop was requested; `where` goes into the message.
void throw_if_stop_requested(const Communicator& comm, const char* where);

}  // namespace crater
