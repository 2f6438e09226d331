#include "crater/model/model_reduction.hpp"

#include <sstream>
#include <string>
#include <vector>

#include "crater/admission/time_step.hpp"
#include "crater/model/auto_sizing.hpp"
#include "crater/model/model_catalogue.hpp"

namespace crater {

namespace {

// The stiffness knob: grain and projectile moduli × s (the wall stays steel).
void scale_moduli(SceneConfig& scene, double stiffness_scale) {
  scene.grain_material.youngs_modulus *= stiffness_scale;
  scene.projectile.material.youngs_modulus *= stiffness_scale;
}

void apply_catalogue_model(SceneConfig& scene, const CatalogueModel& pick) {
  ModelReduction& m = scene.model;
  m.stiffness_scale = pick.stiffness_scale;
  m.quiescence.enabled = pick.quiescence_speed_fraction > 0.0;
  if (m.quiescence.enabled) {
    m.quiescence.speed_fraction = pick.quiescence_speed_fraction;
    m.quiescence.force_fraction = pick.quiescence_force_fraction;
    m.quiescence.quiet_steps = pick.quiescence_quiet_steps;
  }
  m.auto_size.enabled = pick.auto_size;
  scene.numerics.rayleigh_fraction = pick.rayleigh_fraction;
  if (pick.bed_energy_ratio > 0.0) scene.stop.bed_energy_ratio = pick.bed_energy_ratio;
}

// The catalogue was measured on one scene; a model whose time step another scene's impact
// speed or moduli make too coarse (time_step.hpp) is passed over for the next cheapest.
bool time_step_accepted(SceneConfig scene, const CatalogueModel& pick) {
  apply_catalogue_model(scene, pick);
  scale_moduli(scene, pick.stiffness_scale);
  try {
    choose_time_step(scene, impact_speed_of(scene));
    return true;
  } catch (const UnstableTimeStep&) {
    return false;
  }
}

void choose_from_catalogue(SceneConfig& scene, ModelChoice& choice) {
  ModelReduction& m = scene.model;
  std::vector<CatalogueModel> candidates = measured_models();
  std::vector<std::string> passed_over;
  CatalogueModel pick = cheapest_within(candidates, m.error_bound);
  while (pick.name != "finest" && !time_step_accepted(scene, pick)) {
    passed_over.push_back(pick.name);
    std::erase_if(candidates, [&](const CatalogueModel& c) { return c.name == pick.name; });
    pick = cheapest_within(candidates, m.error_bound);
  }
  apply_catalogue_model(scene, pick);
  choice.chosen_model = pick.name;
  std::ostringstream note;
  note << "model.error_bound " << m.error_bound << ": chose '" << pick.name << "' (stiffness × "
       << pick.stiffness_scale << ", dt = " << pick.rayleigh_fraction << " T_R, quiescence "
       << (m.quiescence.enabled ? "on" : "off") << ", auto-size " << (pick.auto_size ? "on" : "off")
       << ", stop.bed_energy_ratio " << scene.stop.bed_energy_ratio << "), measured "
       << pick.speedup << "x faster than the finest model with error " << pick.error
       << " on the small scene (docs/model.md)";
  if (!passed_over.empty()) {
    note << "; passed over, as their time step is too coarse for this scene:";
    for (const std::string& name : passed_over) note << " '" << name << "'";
  }
  choice.warnings.push_back(note.str());
}

}  // namespace

ModelChoice apply_model_reduction(SceneConfig& scene) {
  ModelChoice choice;
  ModelReduction& m = scene.model;
  if (m.error_bound > 0.0) choose_from_catalogue(scene, choice);
  scale_moduli(scene, m.stiffness_scale);
  choice.stiffness_scale = m.stiffness_scale;
  m.stiffness_scale = 1.0;  // applied
  m.error_bound = 0.0;      // chosen
  const SizingAdvice advice = advise_container(scene);
  choice.recommended_container_diameter = advice.container_diameter;
  choice.recommended_bed_depth = advice.bed_depth;
  if (m.auto_size.enabled) {
    apply_sizing(scene, advice);
  } else {
    choice.warnings.insert(choice.warnings.end(), advice.warnings.begin(), advice.warnings.end());
  }
  return choice;
}

}  // namespace crater
