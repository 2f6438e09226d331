// When an observer of a running phase acts, apart from what it does (HOOMD-blue's Triggers;
// LAMMPS' fixes with `nevery`): every step, every n steps, or every Δt of simulated time.
#pragma once

#include <cstdint>

namespace crater {

class Trigger {
 public:
  static Trigger every_step() { return Trigger(1, 0.0, 0.0, 0.0); }
  static Trigger every_steps(std::int64_t n) { return Trigger(n, 0.0, 0.0, 0.0); }
  // Fires at the first step whose time t has t + slack ≥ first, first + interval, ... (at most
  // once per step). The slack absorbs the round-off of a time summed step by step, so that
  // t = 0.002 reached as 0.00199999... still fires.
  static Trigger every_interval(double interval, double first, double slack = 0.0) {
    return Trigger(0, interval, first, slack);
  }

  // Whether to act after `step` steps at time `time`; a time trigger then waits for its next
  // instant.
  bool operator()(std::int64_t step, double time) {
    if (steps_ > 0) return step % steps_ == 0;
    if (time + slack_ < next_) return false;
    next_ += interval_;
    return true;
  }

  // A time trigger's next instant (a checkpoint's state).
  double next() const { return next_; }
  void set_next(double next) { next_ = next; }

 private:
  Trigger(std::int64_t steps, double interval, double first, double slack)
      : steps_(steps), interval_(interval), next_(first), slack_(slack) {}

  std::int64_t steps_;  // > 0: a step trigger
  double interval_;
  double next_;
  double slack_;
};

}  // namespace crater
