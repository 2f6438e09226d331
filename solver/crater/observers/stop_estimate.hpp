// How far a phase is from its stop criterion, for progress reports and their ETAs (the event
// log turns a fraction f after w wall seconds into an ETA of w (1 − f) / f: the measured rate
// times what is left). The fractions are of the phase's simulated time to its estimated end,
// estimated from the stop rule and what the run has measured, not from the time limit alone.
#pragma once

namespace crater {

// The simulated time at which an impact is expected to stop, at time t since touch: the
// projectile slows from v_p to `speed` at its mean deceleration so far, (v_p − speed) / t; it
// stops once below rule.rest_speed and then waits rule.rest_duration (`below_since` ≥ 0: when it
// fell below the rest speed). At most rule.max_time; t itself once the projectile has rested
// long enough (the bed calming is not predicted). −1 when nothing can be said yet (it has not
// slowed).
double impact_end_estimate(double t, double speed, double v_p, double below_since,
                           double rest_speed, double rest_duration, double max_time);

// The elapsed time at which a settling bed's kinetic energy reaches `threshold`, from two
// measurements (e0 at elapsed t0, e1 at t1 > t0) decaying exponentially, not before min_time and
// at most max_time. −1 while the energy does not decay (the grains are still falling).
double calm_end_estimate(double t0, double e0, double t1, double e1, double threshold,
                         double min_time, double max_time);

// The fraction done of a phase at `elapsed` that ends at `end` (−1 unknown): in [0, 0.99] while
// it runs, so that a bar reaches 100 % only when the phase ends.
double fraction_of(double elapsed, double end);

}  // namespace crater
