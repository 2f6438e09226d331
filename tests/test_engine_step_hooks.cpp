// Plug-ins of the time step (solver/crater/step_hooks.hpp): each hook runs at its documented
// point of Simulation::step, state resets reach the plug-ins, and quiescence is installed as a
// plug-in exactly when the settings ask for it.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "crater/simulation/run_accounting.hpp"
#include "engine_test_support.hpp"

namespace crater {
namespace {

// Records the hooks it hears, and grain 0's velocity and force at forces_done and kicked.
class Recorder final : public StepHooks {
 public:
  explicit Recorder(std::vector<std::string>& log) : log_(log) {}
  void lists_rebuilt(StepState&) override { log_.push_back("lists"); }
  std::optional<SleeperWake> pair_loop_view(const Particles&) override {
    log_.push_back("pairs");
    return std::nullopt;
  }
  void forces_done(StepState& s) override {
    log_.push_back("forces");
    velocity_before_kick = s.grains.velocity[0];
    force = s.grains.force[0];
  }
  void kicked(StepState& s) override {
    log_.push_back("kicked");
    velocity_after_kick = s.grains.velocity[0];
  }
  void state_reset(Particles&) override { log_.push_back("reset"); }

  Vec3 velocity_before_kick = Vec3::Zero(), velocity_after_kick = Vec3::Zero();
  Vec3 force = Vec3::Zero();

 private:
  std::vector<std::string>& log_;
};

// Two sand grains falling side by side under gravity, lists rebuilt every step.
Simulation falling_pair(bool quiescence = false) {
  Particles g;
  g.add(0, Vec3(0.0, 0.0, 0.0), 1e-3, testing::kSand.density);
  g.add(1, Vec3(3e-3, 0.0, 0.0), 1e-3, testing::kSand.density);
  SimulationSettings s = testing::settings(1e-6, 9.81);
  s.rebuild_every_step = true;
  if (quiescence) s.quiescence = {true, 1e-3, 50, 0.1};
  return Simulation(g, testing::far_walls(),
                    testing::uniform_model(testing::kSand, testing::kSteel, {0.6, 0.5, 0.1}), s);
}

TEST(StepHooks, EachHookRunsAtItsPointOfTheStep) {
  Simulation sim = falling_pair();
  std::vector<std::string> log;
  auto recorder = std::make_unique<Recorder>(log);
  const Recorder& r = *recorder;
  sim.add_hooks(std::move(recorder));
  sim.run(2);
  // The set-up builds the lists and evaluates the forces once; then each step in its order.
  const std::vector<std::string> expected{"lists",  "pairs", "lists", "pairs",  "forces",
                                          "kicked", "lists", "pairs", "forces", "kicked"};
  EXPECT_EQ(log, expected);
  // forces_done sees the complete force of x(t+dt) (gravity here) before the second half kick,
  // kicked the velocity after it: v(t+dt) = v(t+dt/2) + dt/2 F/m.
  const double m = sim.grains().mass[0];
  EXPECT_DOUBLE_EQ(r.force.y(), -9.81 * m);
  EXPECT_NEAR(r.velocity_after_kick.y() - r.velocity_before_kick.y(), 0.5e-6 * r.force.y() / m,
              1e-18);
  EXPECT_EQ(r.velocity_after_kick, sim.grains().velocity[0]);
}

TEST(StepHooks, StateResetsReachThePlugIns) {
  Simulation sim = falling_pair();
  std::vector<std::string> log;
  sim.add_hooks(std::make_unique<Recorder>(log));
  sim.run(1);
  log.clear();
  sim.shift_vertically(0.01);
  sim.clear_contact_histories();
  sim.keep_grains({true, false});
  EXPECT_EQ(log, (std::vector<std::string>{"reset", "reset", "reset"}));
  EXPECT_EQ(sim.grains().owned(), 1u);
}

TEST(StepHooks, QuiescenceIsAPlugInInstalledByItsSettings) {
  const Simulation plain = falling_pair(false);
  Simulation quiet = falling_pair(true);
  EXPECT_EQ(plain.hooks_of<QuiescenceTracker>(), nullptr);
  ASSERT_NE(quiet.hooks_of<QuiescenceTracker>(), nullptr);
  EXPECT_EQ(quiet.hooks_of<Recorder>(), nullptr);
  EXPECT_DOUBLE_EQ(awake_fraction(plain), 1.0);
  quiet.run(10);  // falling grains are not force-balanced: none sleeps
  EXPECT_DOUBLE_EQ(awake_fraction(quiet), 1.0);
}

}  // namespace
}  // namespace crater
