// The stability map's probes at representative points chosen from the physics (docs/stability.md):
// a stable step, the explicit-integration limit of the Hertz contact from either side, a step
// the Rayleigh time accepts but the Hertz time at impact speed does not, and agreement of the
// classes with choose_time_step over a coarse sweep.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "crater/admission/time_step.hpp"
#include "crater/analysis/stability_probe.hpp"
#include "crater/contact/hertz_estimates.hpp"
#include "crater/random_insertion.hpp"
#include "crater/run_plan.hpp"
#include "crater/spec/spec_adapter.hpp"

namespace crater {
namespace {

StabilityPoint sand(double youngs, double speed) {
  StabilityPoint p;
  p.grain = Material{youngs, 0.3, 2600.0};
  p.speed = speed;
  return p;
}

double grain_rayleigh_time(const StabilityPoint& p) {
  return rayleigh_time(0.5 * p.diameter, p.grain);
}

// The stiffer contact of a probe scene: the grain against the steel projectile.
HertzContact grain_projectile(const StabilityPoint& p) {
  const SceneConfig s = probe_scene(p);
  const double r = 0.5 * p.diameter, big_r = 0.5 * s.projectile.diameter;
  const ContactParameters c =
      make_contact_parameters(p.grain, s.projectile.material, s.grain_projectile);
  return hertz_contact(r, sphere_mass(r, p.grain.density), big_r,
                       sphere_mass(big_r, s.projectile.material.density), c);
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// ω_max T_H: ω_max² = k_max / m_c = (15/8) v² / δ_max² by the energy balance, and the undamped
// Hertz collision lasts 2.943 δ_max / v, so ω_max T_H = √(15/8) · 2.943 = 4.03 at any E and v.
TEST(HertzEstimates, VerletLimitIsHalfAHertzTimeAtAnyStiffnessAndSpeed) {
  for (double e : {1e6, 1e8, 1e9}) {
    for (double v : {0.1, 4.43}) {
      const HertzContact c = grain_projectile(sand(e, v));
      const double t_h = hertz_contact_time(c.m_c, c.r_c, c.e_c, v);
      const double omega = 2.0 / verlet_critical_time_step(c, v);
      EXPECT_NEAR(omega * t_h, std::sqrt(15.0 / 8.0) * 2.943, 0.01) << "E = " << e << ", v = " << v;
    }
  }
}

// With a converged step and no damping the engine's deepest overlap is the energy-balance δ_max.
TEST(HertzEstimates, PeakOverlapMatchesTheEnginesElasticCollision) {
  StabilityPoint p = sand(1e8, 1.0);
  p.restitution = 1.0;
  const HertzContact c = grain_projectile(p);
  p.time_step = hertz_contact_time(c.m_c, c.r_c, c.e_c, p.speed) / 1000.0;
  const CollisionMeasurement m =
      head_on_collision(probe_scene(p), CollisionTarget::kProjectile, p.speed, p.time_step, 0.5);
  const double predicted = hertz_peak_overlap(c, p.speed) / (0.5 * p.diameter);
  EXPECT_NEAR(m.peak_overlap_ratio, predicted, 1e-3 * predicted);
  EXPECT_NEAR(m.restitution, 1.0, 1e-3);
}

// (i) dt = 0.05 T_R for the demo scenes' sand (E = 10⁷ Pa) at 1 m/s: the collision against the
// projectile lasts T_H ≈ 2 T_R, about 40 steps, beyond the 25 at which the solver starts to warn.
TEST(StabilityMap, StablePointRunsCleanWithinTheBounds) {
  StabilityPoint p = sand(1e7, 1.0);
  p.time_step = 0.05 * grain_rayleigh_time(p);
  const StabilityReport r = probe_stability(p);
  ASSERT_GT(r.hertz_time / p.time_step, kWarnStepsPerCollision);
  EXPECT_EQ(r.cls, StabilityClass::kStable) << r.reason;
  EXPECT_TRUE(r.grains.failure.empty() && r.projectile.failure.empty() && r.pack.failure.empty());
  EXPECT_LT(r.restitution_error, kRestitutionErrorBound);
  EXPECT_LT(r.pack.energy_drift, kEnergyDriftBound);
  EXPECT_GT(r.pack.collisions_per_grain, 3.0);  // the pack did collide
  EXPECT_EQ(r.verdict, StepVerdict::kAccept) << r.verdict_message;
}

// (ii) Above the Verlet limit 2/ω_max of the grain–projectile contact (the paper's sand at 1 m/s)
// a collision gains energy; the engine stops with a blow-up naming the time step, and
// choose_time_step refuses the step first.
TEST(StabilityMap, AboveTheVerletLimitTheBlowUpIsDetectedAndTheStepRefused) {
  StabilityPoint p = sand(1e8, 1.0);
  p.time_step = 1.5 * verlet_critical_time_step(grain_projectile(p), p.speed);
  const StabilityReport r = probe_stability(p);
  EXPECT_EQ(r.cls, StabilityClass::kUnstable) << r.reason;
  EXPECT_TRUE(contains(r.reason, "blow-up") && contains(r.reason, "time step")) << r.reason;
  EXPECT_EQ(r.verdict, StepVerdict::kRefuse);
  EXPECT_TRUE(contains(r.verdict_message, "numerics.time_step")) << r.verdict_message;
}

// Below it (ω_max dt = 1, four steps per collision) the same collisions stay bounded: nothing is
// stopped and no energy is created, though the rebound is off (and the step is still refused).
TEST(StabilityMap, BelowTheVerletLimitCollisionsStayBounded) {
  StabilityPoint p = sand(1e8, 1.0);
  p.time_step = 0.5 * verlet_critical_time_step(grain_projectile(p), p.speed);
  const StabilityReport r = probe_stability(p);
  EXPECT_NE(r.cls, StabilityClass::kUnstable) << r.reason;
  EXPECT_TRUE(r.grains.separated && r.projectile.separated);
  EXPECT_LT(std::max(r.grains.restitution, r.projectile.restitution), 1.0);
  EXPECT_TRUE(r.pack.failure.empty()) << r.pack.failure;
  EXPECT_EQ(r.verdict, StepVerdict::kRefuse);
}

// The collision floor of choose_time_step (kMinStepsPerCollision) sits a factor 2 in dt inside
// the unstable edge (2.55 steps): just above it the probes stay bounded and the step is run with
// a warning; just below it the step is refused.
TEST(StabilityMap, AtTheCollisionFloorCollisionsStayBoundedAndTheStepIsWarned) {
  StabilityPoint p = sand(1e8, 1.4);  // small.json's sand and impact speed
  const HertzContact c = grain_projectile(p);
  const double t_h = hertz_contact_time(c.m_c, c.r_c, c.e_c, p.speed);
  p.time_step = t_h / (1.05 * kMinStepsPerCollision);
  ASSERT_LT(p.time_step, kMaxRayleighFraction * grain_rayleigh_time(p));
  const StabilityReport above = probe_stability(p);
  EXPECT_NE(above.cls, StabilityClass::kUnstable) << above.reason;
  EXPECT_TRUE(above.grains.separated && above.projectile.separated);
  EXPECT_LT(std::max(above.grains.restitution, above.projectile.restitution), 1.0);
  EXPECT_EQ(above.verdict, StepVerdict::kWarn) << above.verdict_message;

  p.time_step = t_h / (0.95 * kMinStepsPerCollision);
  EXPECT_EQ(probe_stability(p).verdict, StepVerdict::kRefuse);
}

// (iii) A 1 m drop (4.43 m/s) on E = 10⁷ Pa sand at dt = 0.4 T_R: below the Rayleigh refusal
// limit, but T_H ≈ 1.5 T_R gives under 4 steps per collision. The rebound is off by more than
// the bound, and choose_time_step refuses it for the collision, not for the Rayleigh fraction.
TEST(StabilityMap, RayleighTimeAloneWouldAcceptAStepTheImpactSpeedMakesInaccurate) {
  StabilityPoint p = sand(1e7, 4.43);
  p.time_step = 0.4 * grain_rayleigh_time(p);
  const StabilityReport r = probe_stability(p);
  ASSERT_LT(p.time_step, kMaxRayleighFraction * r.rayleigh_time);
  ASSERT_LT(r.hertz_time / p.time_step, kMinStepsPerCollision);
  EXPECT_EQ(r.cls, StabilityClass::kInaccurate) << r.reason;
  EXPECT_GT(r.restitution_error, kRestitutionErrorBound);
  EXPECT_EQ(r.verdict, StepVerdict::kRefuse);
  EXPECT_TRUE(contains(r.verdict_message, "numerics.time_step")) << r.verdict_message;
  EXPECT_TRUE(contains(r.verdict_message, "steps")) << r.verdict_message;
}

// The bed's step is checked against the pour's own collisions. small.json settles at 0.1 × the
// moduli (bed.settling_stiffness_scale), where the projectile's collision at V_p is the shortest
// of all; but no projectile is in the pour. Its shortest collision is two of the smallest grains
// meeting at the speed of a fall down the whole column, √(2 g H): the Hertz time of that
// collision, longer than the projectile's, is the one the step is measured against, and the
// message names it. Same step either way.
TEST(BedTimeStep, TheSoftPourIsCheckedAgainstItsOwnCollisionsNotTheProjectiles) {
  const SceneConfig scene =
      resolve(load_scene_file(std::string(CRATER_SOURCE_DIR) + "/deploy/scenes/small.json")).scene;
  ASSERT_LT(scene.bed.settling_stiffness_scale, 1.0);
  SceneConfig soft = scene;  // the moduli the pour runs at (bed_preparation.cpp)
  soft.grain_material.youngs_modulus *= scene.bed.settling_stiffness_scale;
  soft.projectile.material.youngs_modulus *= scene.bed.settling_stiffness_scale;
  const TimeStepChoice as_impact = plan_for(soft).time_step;
  const double pour_speed = std::sqrt(2.0 * soft.numerics.gravity * insertion_height(soft));
  const TimeStepChoice as_pour = choose_bed_time_step(soft, pour_speed);
  EXPECT_EQ(as_pour.time_step, as_impact.time_step);

  const double r = 0.5 * size_range(soft.size_distribution).d_min;
  const double m = soft.grain_material.density * (4.0 / 3.0) * M_PI * r * r * r;
  const double e_c =
      make_contact_parameters(soft.grain_material, soft.grain_material, soft.grain_grain)
          .effective_youngs;
  EXPECT_DOUBLE_EQ(as_pour.hertz_time_grains,
                   hertz_contact_time(0.5 * m, 0.5 * r, e_c, pour_speed));
  EXPECT_GT(as_pour.hertz_time_grains, as_impact.hertz_time_impact);
  for (const std::string& w : as_pour.warnings) {
    EXPECT_TRUE(contains(w, "grain collision at the pour's speed") || contains(w, "Rayleigh time"))
        << w;
  }
}

// bed.rayleigh_fraction sets the bed's step alone: that fraction of the smallest grain's
// Rayleigh time, whatever numerics says, while the impact keeps numerics' step; the check names
// the bed's field.
TEST(BedTimeStep, TheBedsOwnFractionSetsItsStepAndNotTheImpacts) {
  SceneConfig scene =
      resolve(load_scene_file(std::string(CRATER_SOURCE_DIR) + "/deploy/scenes/paper_3x.json"))
          .scene;
  scene.bed.rayleigh_fraction = 0.25;
  const double pour_speed = std::sqrt(2.0 * scene.numerics.gravity * insertion_height(scene));
  const TimeStepChoice bed = choose_bed_time_step(scene, pour_speed);
  const TimeStepChoice impact = plan_for(scene).time_step;
  const double r = 0.5 * size_range(scene.size_distribution).d_min;
  EXPECT_DOUBLE_EQ(bed.time_step, 0.25 * rayleigh_time(r, scene.grain_material));
  EXPECT_DOUBLE_EQ(impact.time_step, scene.numerics.rayleigh_fraction * impact.rayleigh_time);
  EXPECT_LT(impact.time_step, bed.time_step);
  bool warned = false;  // 0.25 is above the recommended 0.2 of T_R
  for (const std::string& w : bed.warnings) warned = warned || contains(w, "Rayleigh time");
  EXPECT_TRUE(warned);

  // Allowed by validation, but too coarse for grains meeting at 1 km/s (the Hertz time falls as
  // v^(-1/5)): the refusal names the bed's field, not numerics'.
  scene.bed.rayleigh_fraction = 0.5;
  try {
    choose_bed_time_step(scene, 1000.0);
    ADD_FAILURE() << "a step resolving the pour's collision in under 5 steps was accepted";
  } catch (const UnstableTimeStep& e) {
    EXPECT_TRUE(contains(e.what(), "bed.rayleigh_fraction")) << e.what();
  }
}

// Sand of 10⁶ Pa struck at 10 m/s would overlap by more than its radius (δ_max ≈ 1.1 r): no
// time step helps. The paper's sand at 1 m/s overlaps by 3 % of r.
TEST(StabilityMap, TooSoftIsAPropertyOfStiffnessAndSpeed) {
  EXPECT_TRUE(too_soft_for_speed(sand(1e6, 10.0)));
  EXPECT_FALSE(too_soft_for_speed(sand(1e8, 1.0)));
}

// (iv) Over a coarse sweep (dt from 0.02 to 3 T_R), no step choose_time_step accepts without a
// warning blows up, and every step that blows up is refused.
TEST(StabilityMap, ClassesAgreeWithChooseTimeStep) {
  int accepted = 0, unstable = 0;
  for (double e : {1e6, 1e7, 1e8, 1e9}) {
    for (double v : {0.1, 1.0, 4.43}) {
      StabilityPoint p = sand(e, v);
      const bool soft = too_soft_for_speed(p);
      for (double f = 0.02; f < 3.01; f *= 1.75) {
        p.time_step = f * grain_rayleigh_time(p);
        const StabilityReport r = probe_stability(p, soft);
        const std::string where = "E = " + std::to_string(e) + ", v = " + std::to_string(v) +
                                  ", dt/T_R = " + std::to_string(f);
        if (r.verdict == StepVerdict::kAccept) {
          ++accepted;
          EXPECT_NE(r.cls, StabilityClass::kUnstable) << where << ": " << r.reason;
        }
        if (r.cls == StabilityClass::kUnstable) {
          ++unstable;
          EXPECT_EQ(r.verdict, StepVerdict::kRefuse) << where;
        }
      }
    }
  }
  EXPECT_GT(accepted, 10);  // both sides were sampled
  EXPECT_GT(unstable, 10);
}

}  // namespace
}  // namespace crater
