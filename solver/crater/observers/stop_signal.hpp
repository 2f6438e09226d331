// A clean stop on SIGTERM, SIGINT or SIGUSR1 (a cancelled job): the handler only sets a flag; the
// long loops (settling, relaxation, impact) poll it between steps, all ranks agree on it with one
// reduction, and the run ends by throwing RunStopped, leaving no half-written result.
// SIGUSR1 is how a job under mpirun is stopped: Open MPI 4.1's mpirun forwards it to every rank
// at once, whereas a SIGTERM sent to mpirun reaches the ranks only after its
// odls_base_sigkill_timeout (1 s), with SIGKILL 1 s later, too soon for a checkpoint of a large
// bed (6–9 s at 10⁶ grains; measured, docs/engine.md "Running it").
#pragma once

#include <stdexcept>
#include <string>

#include "crater/parallel/communicator.hpp"

namespace crater {

class RunStopped : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Makes SIGTERM, SIGINT and SIGUSR1 request a stop instead of killing the process.
void install_stop_signal_handlers();

// Collective: true on every rank once any rank has received a stop signal.
bool stop_requested(const Communicator& comm);

// Throws RunStopped (on every rank) if a stop was requested; `where` goes into the message.
void throw_if_stop_requested(const Communicator& comm, const char* where);

// Collective: ends a run stopped by a signal once its checkpoint is on disk, by throwing
// RunStopped on every rank after rank 0's write. No rank may exit first: mpirun ends the whole
// job at the first rank's nonzero exit, which would cut rank 0's write short.
[[noreturn]] void stop_after_checkpoint(const Communicator& comm, const std::string& message);

}  // namespace crater
