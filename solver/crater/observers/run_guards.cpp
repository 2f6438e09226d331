#include "crater/observers/run_guards.hpp"

#include <stdexcept>
#include <string>

#include "crater/observers/stop_signal.hpp"

namespace crater {

void poll_stop_signal(const Simulation& sim) { throw_if_stop_requested(sim.comm(), "impact"); }

void guard_bottom(const Simulation& sim) {
  const double bottom = sim.walls().bottom;
  if (!(sim.projectile().position.y() - sim.projectile().radius < bottom)) return;
  throw std::runtime_error("the projectile reached the container bottom: the bed (" +
                           std::to_string(-bottom) +
                           " m) is too shallow for this impact; raise the grain counts");
}

}  // namespace crater
