// Observers of a running phase, each with its trigger, and the loop that runs them around the
// steps. An observer is any callable taking the simulation; it reads the state and records or
// reports it (or throws to end the run), and never changes the physics.
#pragma once

#include <functional>
#include <stdexcept>
#include <utility>
#include <vector>

#include "crater/observers/trigger.hpp"
#include "crater/simulation/simulation.hpp"

namespace crater {

using Observer = std::function<void(const Simulation&)>;

class ObserverList {
 public:
  // Observers run in the order they were added.
  void add(Trigger when, Observer observer) { entries_.push_back({when, std::move(observer)}); }
  void run(const Simulation& sim) {
    for (Entry& e : entries_) {
      if (e.when(sim.step_count(), sim.time())) e.observer(sim);
    }
  }

  // The triggers' next instants, in order (a checkpoint's state), and their restoration.
  std::vector<double> trigger_state() const {
    std::vector<double> next;
    for (const Entry& e : entries_) next.push_back(e.when.next());
    return next;
  }
  void restore_trigger_state(const std::vector<double>& next) {
    if (next.size() != entries_.size()) {
      throw std::runtime_error("the checkpoint's observers differ from this run's");
    }
    for (std::size_t k = 0; k < next.size(); ++k) entries_[k].when.set_next(next[k]);
  }

 private:
  struct Entry {
    Trigger when;
    Observer observer;
  };
  std::vector<Entry> entries_;
};

// Steps until `done()` holds after a step: `before` sees the state each step starts from (the
// first at t = 0), `after` the state each step ends with, before `done()` is asked.
template <class Done>
void run_observed(Simulation& sim, ObserverList& before, ObserverList& after, Done&& done) {
  for (;;) {
    before.run(sim);
    sim.step();
    after.run(sim);
    if (done()) return;
  }
}

}  // namespace crater
