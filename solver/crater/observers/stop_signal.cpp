#include "crater/observers/stop_signal.hpp"

#include <csignal>
#include <string>

namespace crater {

namespace {

volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void record_stop_signal(int signal_number) { g_stop_signal = signal_number; }

}  // namespace

void install_stop_signal_handlers() {
  std::signal(SIGTERM, record_stop_signal);
  std::signal(SIGINT, record_stop_signal);
  std::signal(SIGUSR1, record_stop_signal);
}

bool stop_requested(const Communicator& comm) {
  return comm.max(g_stop_signal != 0 ? 1.0 : 0.0) > 0.0;
}

void throw_if_stop_requested(const Communicator& comm, const char* where) {
  if (stop_requested(comm)) throw RunStopped(std::string("stopped by a signal during ") + where);
}

void stop_after_checkpoint(const Communicator& comm, const std::string& message) {
  comm.max(0.0);  // a reduction: no rank returns before rank 0, which wrote the checkpoint, joins
  throw RunStopped(message);
}

}  // namespace crater
