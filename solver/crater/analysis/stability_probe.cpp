#include "crater/analysis/stability_probe.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "crater/admission/time_step.hpp"
#include "crater/bed_preparation.hpp"
#include "crater/contact/contact_parameters.hpp"
#include "crater/contact/hertz_estimates.hpp"

namespace crater {

const char* to_string(StabilityClass c) {
  switch (c) {
    case StabilityClass::kStable:
      return "stable";
    case StabilityClass::kInaccurate:
      return "inaccurate";
    case StabilityClass::kUnstable:
      return "unstable";
    case StabilityClass::kTooSoft:
      return "too_soft";
  }
  return "?";
}

const char* to_string(StepVerdict v) {
  switch (v) {
    case StepVerdict::kAccept:
      return "accept";
    case StepVerdict::kWarn:
      return "warn";
    case StepVerdict::kRefuse:
      return "refuse";
  }
  return "?";
}

SceneConfig probe_scene(const StabilityPoint& point) {
  SceneConfig s;
  s.name = "stability probe";
  s.grain_material = point.grain;
  s.size_distribution = {{point.diameter, 1}};
  for (PairCoefficients* c : {&s.grain_grain, &s.grain_projectile, &s.grain_wall}) {
    c->restitution = point.restitution;
  }
  s.projectile.impact_speed = point.speed;
  s.numerics.time_step = point.time_step;
  return s;
}

namespace {

// Phases of the first contact within a step; spread so that no special alignment is sampled.
constexpr double kPhases[] = {0.1, 0.3, 0.5, 0.7, 0.9};

double restitution_error(const CollisionMeasurement& m, double epsilon) {
  return m.separated ? std::abs(m.restitution - epsilon) / epsilon : INFINITY;
}

// A stopped run is worst, then one that never separated, then the larger restitution error.
bool worse(const CollisionMeasurement& a, const CollisionMeasurement& b, double epsilon) {
  if (a.failure.empty() != b.failure.empty()) return !a.failure.empty();
  return restitution_error(a, epsilon) > restitution_error(b, epsilon);
}

CollisionMeasurement worst_collision(const SceneConfig& scene, CollisionTarget target,
                                     const StabilityPoint& p) {
  CollisionMeasurement worst;
  bool first = true;
  double peak = 0.0;
  for (double phase : kPhases) {
    const CollisionMeasurement m = head_on_collision(scene, target, p.speed, p.time_step, phase);
    peak = std::max(peak, m.peak_overlap_ratio);
    if (first || worse(m, worst, p.restitution)) worst = m;
    first = false;
  }
  worst.peak_overlap_ratio = peak;
  return worst;
}

void add_time_scales(const SceneConfig& scene, const StabilityPoint& p, StabilityReport& r) {
  const double radius = 0.5 * p.diameter;
  const double m = sphere_mass(radius, p.grain.density);
  const double big_r = 0.5 * scene.projectile.diameter;
  const double big_m = sphere_mass(big_r, scene.projectile.material.density);
  const ContactParameters gg = make_contact_parameters(p.grain, p.grain, scene.grain_grain);
  const ContactParameters gp =
      make_contact_parameters(p.grain, scene.projectile.material, scene.grain_projectile);
  const HertzContact pairs[] = {hertz_contact(radius, m, radius, m, gg),
                                hertz_contact(radius, m, big_r, big_m, gp)};
  r.rayleigh_time = rayleigh_time(radius, p.grain);
  r.hertz_time = INFINITY;
  r.critical_time_step = INFINITY;
  for (const HertzContact& c : pairs) {
    r.hertz_time = std::min(r.hertz_time, hertz_contact_time(c.m_c, c.r_c, c.e_c, p.speed));
    r.critical_time_step = std::min(r.critical_time_step, verlet_critical_time_step(c, p.speed));
    r.predicted_overlap_ratio =
        std::max(r.predicted_overlap_ratio, hertz_peak_overlap(c, p.speed) / radius);
  }
}

void add_verdict(const SceneConfig& scene, double speed, StabilityReport& r) {
  try {
    const TimeStepChoice c = choose_time_step(scene, speed);
    r.verdict = c.warnings.empty() ? StepVerdict::kAccept : StepVerdict::kWarn;
    for (const auto& w : c.warnings) {
      r.verdict_message += (r.verdict_message.empty() ? "" : "; ") + w;
    }
  } catch (const UnstableTimeStep& e) {
    r.verdict = StepVerdict::kRefuse;
    r.verdict_message = e.what();
  }
}

// The first rule that applies, in the order of the header's list.
void classify(const SceneConfig& scene, const StabilityPoint& p, bool soft, StabilityReport& r) {
  const double growth = simulation_settings(scene, p.time_step).energy_growth_tolerance;
  const double rebound = std::max(r.grains.restitution, r.projectile.restitution);
  std::ostringstream why;
  r.cls = StabilityClass::kUnstable;
  if (soft) {
    r.cls = StabilityClass::kTooSoft;
    why << "grains too soft for " << p.speed << " m/s: overlaps pass "
        << scene.numerics.max_overlap_fraction << " r at any time step";
  } else if (!r.grains.failure.empty() || !r.projectile.failure.empty() ||
             !r.pack.failure.empty()) {
    why << (!r.grains.failure.empty()       ? r.grains.failure
            : !r.projectile.failure.empty() ? r.projectile.failure
                                            : r.pack.failure);
  } else if (!r.grains.separated || !r.projectile.separated) {
    why << "a collision never ended";
  } else if (rebound > 1.0) {
    why << "a dissipative collision created energy (restitution " << rebound << ")";
  } else if (p.run_pack && r.pack.energy_change > growth) {
    why << "pack energy grew by " << r.pack.energy_change;
  } else if (r.restitution_error > kRestitutionErrorBound ||
             (p.run_pack && r.pack.energy_drift > kEnergyDriftBound)) {
    r.cls = StabilityClass::kInaccurate;
    why << "restitution error " << r.restitution_error << ", energy drift " << r.pack.energy_drift;
  } else {
    r.cls = StabilityClass::kStable;
  }
  r.reason = why.str();
}

}  // namespace

bool too_soft_for_speed(const StabilityPoint& point) {
  StabilityReport scales;
  add_time_scales(probe_scene(point), point, scales);
  const double limit = Numerics{}.max_overlap_fraction;
  if (scales.predicted_overlap_ratio > limit) return true;
  StabilityPoint fine = point;
  fine.time_step = scales.hertz_time / kReferenceStepsPerCollision;
  const SceneConfig scene = probe_scene(fine);
  for (CollisionTarget t : {CollisionTarget::kGrain, CollisionTarget::kProjectile}) {
    if (head_on_collision(scene, t, fine.speed, fine.time_step, kPhases[0]).peak_overlap_ratio >
        limit) {
      return true;
    }
  }
  return point.run_pack && elastic_pack_energy(scene, fine.speed, fine.time_step, kPackHertzTimes)
                                   .peak_overlap_ratio > limit;
}

StabilityReport probe_stability(const StabilityPoint& p, std::optional<bool> too_soft) {
  const SceneConfig scene = probe_scene(p);
  StabilityReport r;
  add_time_scales(scene, p, r);
  add_verdict(scene, p.speed, r);
  r.grains = worst_collision(scene, CollisionTarget::kGrain, p);
  r.projectile = worst_collision(scene, CollisionTarget::kProjectile, p);
  if (p.run_pack) r.pack = elastic_pack_energy(scene, p.speed, p.time_step, kPackHertzTimes);
  r.restitution_error = std::max(restitution_error(r.grains, p.restitution),
                                 restitution_error(r.projectile, p.restitution));
  r.peak_overlap_ratio = std::max(
      {r.grains.peak_overlap_ratio, r.projectile.peak_overlap_ratio, r.pack.peak_overlap_ratio});
  classify(scene, p, too_soft ? *too_soft : too_soft_for_speed(p), r);
  return r;
}

}  // namespace crater
