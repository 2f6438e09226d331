// Triggers of the impact's observers (solver/crater/observers/): step triggers fire on multiples
// of their period, time triggers once per step at the first step at or past each instant, and
// the stop reason's text is what summaries have always recorded.
#include <gtest/gtest.h>

#include <vector>

#include "crater/observers/stop_criterion.hpp"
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

}  // namespace
}  // namespace crater
