// Triggers of the impact's observers (solver/crater/observers/): step triggers fire on multiples
// of their period, time triggers once per step at the first step at or past each instant, and
// the stop reason's text is what summaries have always recorded; the ETAs' estimates of when a
// phase meets its stop rule.
#include <gtest/gtest.h>

#include <vector>

#include "crater/observers/stop_criterion.hpp"
#include "crater/observers/stop_estimate.hpp"
#include "crater/observers/trigger.hpp"

namespace crater {
namespace {

TEST(Trigger, EveryStepsFiresOnMultiples) {
  Trigger t = Trigger::every_steps(100);
  EXPECT_FALSE(t(99, 0.0));
  EXPECT_TRUE(t(100, 0.0));
  EXPECT_TRUE(t(200, 0.0));
  Trigger each = Trigger::every_step();
  EXPECT_TRUE(each(7, 0.0));
}

TEST(Trigger, IntervalFiresOncePerStepAtOrPastEachInstant) {
  Trigger t = Trigger::every_interval(1.0, 1.0);
  std::vector<int> fired;
  const double times[] = {0.5, 0.999, 1.0, 1.5, 2.7, 2.8, 3.0};
  for (int k = 0; k < 7; ++k) {
    if (t(k, times[k])) fired.push_back(k);
  }
  // 1.0 at t = 1.0, 2.0 at t = 2.7, 3.0 at t = 3.0 (2.8 is before it).
  EXPECT_EQ(fired, (std::vector<int>{2, 4, 6}));
}

TEST(Trigger, SlackAbsorbsRoundOffOfSummedSteps) {
  Trigger t = Trigger::every_interval(0.002, 0.0, 1e-12);
  EXPECT_TRUE(t(0, 0.0));
  double time = 0.0;
  for (int k = 0; k < 20; ++k) time += 1e-4;  // 0.0019999999999999996
  EXPECT_TRUE(t(20, time));
}

TEST(StopReason, TextsAreTheSummaryStrings) {
  EXPECT_EQ(stop_reason_text(StopReason::kTimeLimit), "time limit (stop.max_time)");
  EXPECT_EQ(stop_reason_text(StopReason::kAtRest), "projectile at rest and bed calm");
  EXPECT_EQ(stop_reason_text(StopReason::kRunning), "");
}

// ETAs from the stop rule (issue 33): an impact decelerating uniformly from 2 m/s is expected to
// stop when its speed reaches the rest speed, plus the rest duration; after it fell below, at
// the rest's end; never past max_time; unknown while it has not slowed.
TEST(StopEstimate, ImpactEndFromTheMeanDeceleration) {
  // 2 m/s to 1 m/s in 10 ms: 100 m/s², so 0.99 m/s more to the rest speed 0.01 takes 9.9 ms.
  EXPECT_NEAR(impact_end_estimate(0.010, 1.0, 2.0, -1.0, 0.01, 0.005, 1.0), 0.010 + 0.0099 + 0.005,
              1e-12);
  EXPECT_DOUBLE_EQ(impact_end_estimate(0.030, 0.001, 2.0, 0.025, 0.01, 0.005, 1.0), 0.030);
  EXPECT_DOUBLE_EQ(impact_end_estimate(0.026, 0.001, 2.0, 0.025, 0.01, 0.005, 1.0), 0.030);
  EXPECT_DOUBLE_EQ(impact_end_estimate(0.010, 1.999, 2.0, -1.0, 0.01, 0.005, 0.05), 0.05);
  EXPECT_EQ(impact_end_estimate(0.001, 2.1, 2.0, -1.0, 0.01, 0.005, 1.0), -1.0);
  EXPECT_EQ(impact_end_estimate(0.0, 2.0, 2.0, -1.0, 0.01, 0.005, 1.0), -1.0);
}

// A bed's energy halving every 0.1 s from 8 J reaches 1 J three halvings on; not before min_time,
// at most max_time; unknown while it grows.
TEST(StopEstimate, CalmEndFromTheEnergyDecay) {
  EXPECT_NEAR(calm_end_estimate(0.1, 8.0, 0.2, 4.0, 1.0, 0.0, 10.0), 0.4, 1e-12);
  EXPECT_NEAR(calm_end_estimate(0.1, 8.0, 0.2, 4.0, 1.0, 0.7, 10.0), 0.7, 1e-12);
  EXPECT_NEAR(calm_end_estimate(0.1, 8.0, 0.2, 4.0, 1.0, 0.0, 0.3), 0.3, 1e-12);
  EXPECT_EQ(calm_end_estimate(0.1, 4.0, 0.2, 8.0, 1.0, 0.0, 10.0), -1.0);
  EXPECT_NEAR(calm_end_estimate(0.1, 4.0, 0.2, 0.5, 1.0, 0.0, 10.0), 0.2, 1e-12);
  EXPECT_EQ(fraction_of(0.2, 0.4), 0.5);
  EXPECT_EQ(fraction_of(0.5, 0.4), 0.99);  // a running phase is never shown done
  EXPECT_EQ(fraction_of(0.2, -1.0), -1.0);
}

}  // namespace
}  // namespace crater
