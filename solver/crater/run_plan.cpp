#include "crater/run_plan.hpp"

#include <utility>

#include "crater/admission/impact_admission.hpp"
#include "crater/admission/scene_validation.hpp"
#include "crater/contact/contact_forms.hpp"
#include "crater/model/impact_point_check.hpp"
#include "crater/state/projectile.hpp"

namespace crater {
namespace {

ModelRecord model_record(const SceneConfig& scene, const TimeStepChoice& dt,
                         const ModelChoice& choice) {
  ModelRecord m;
  m.stiffness_scale = choice.stiffness_scale;
  m.grain_youngs_modulus = scene.grain_material.youngs_modulus;
  m.projectile_youngs_modulus = scene.projectile.material.youngs_modulus;
  m.rayleigh_fraction = dt.time_step / dt.rayleigh_time;
  m.quiescence = scene.model.quiescence.enabled;
  m.auto_sized = scene.model.auto_size.enabled;
  m.recommended_container_diameter = choice.recommended_container_diameter;
  m.recommended_bed_depth = choice.recommended_bed_depth;
  m.chosen_model = choice.chosen_model;
  m.rolling_model = std::string(rolling_model_name(scene.contact_law.rolling));
  m.tangential_model = std::string(tangential_model_name(scene.contact_law.tangential));
  return m;
}

// Sleep and wake speed relative to V_p (docs/model.md, "quiescence").
SimulationSettings impact_settings(const SceneConfig& scene, double time_step, double v_p) {
  SimulationSettings settings = simulation_settings(scene, time_step);
  const Quiescence& q = scene.model.quiescence;
  if (q.enabled) {
    settings.quiescence = {true, q.speed_fraction * v_p, static_cast<std::int32_t>(q.quiet_steps),
                           q.force_fraction};
  }
  return settings;
}

// At rest below 1 % of V_p unless given; the bed calm below a fraction of K_v = m_p V_p² / 2.
StopRule stop_rule(const SceneConfig& scene, double v_p) {
  const double mass =
      ProjectileState::make(scene.projectile.diameter, scene.projectile.material.density).mass;
  const double k_v = 0.5 * mass * v_p * v_p;
  return {scene.stop.rest_speed > 0 ? scene.stop.rest_speed : 0.01 * v_p, scene.stop.rest_duration,
          scene.stop.bed_energy_ratio * k_v, scene.stop.max_time};
}

}  // namespace

SimulationSettings simulation_settings(const SceneConfig& scene, double time_step) {
  SimulationSettings s;
  s.time_step = time_step;
  s.gravity = Vec3(0.0, -scene.numerics.gravity, 0.0);
  s.skin = scene.numerics.skin_fraction * size_range(scene.size_distribution).d_max;
  s.max_overlap_fraction = scene.numerics.max_overlap_fraction;
  s.hot_skin_factor = scene.numerics.hot_skin_factor;
  return s;
}

RunPlan resolve(const SceneConfig& asked) {
  SceneConfig scene = asked;
  ModelChoice choice = apply_model_reduction(scene);
  validate_scene(scene);
  // The impact's own limits, else it fails after its bed is made; against the container the
  // run will have (auto-sizing may have widened it).
  validate_impact(scene, choice.stiffness_scale);
  check_impact_point(scene);
  return plan_for(scene, std::move(choice));
}

RunPlan plan_for(const SceneConfig& scene, ModelChoice choice) {
  RunPlan plan;
  plan.scene = scene;
  plan.impact_speed = impact_speed_of(scene);
  plan.time_step = choose_time_step(scene, plan.impact_speed);
  plan.impact = impact_settings(scene, plan.time_step.time_step, plan.impact_speed);
  plan.stop = stop_rule(scene, plan.impact_speed);
  plan.model = model_record(scene, plan.time_step, choice);
  plan.warnings = plan.time_step.warnings;
  plan.warnings.insert(plan.warnings.end(), choice.warnings.begin(), choice.warnings.end());
  return plan;
}

}  // namespace crater
