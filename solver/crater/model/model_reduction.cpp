#include "crater/model/model_reduction.hpp"

#include <sstream>

#include "crater/model/auto_sizing.hpp"
#include "crater/model/model_catalogue.hpp"

namespace crater {

namespace {

void choose_from_catalogue(SceneConfig& scene) {
  ModelReduction& m = scene.model;
  const CatalogueModel pick = cheapest_within(measured_models(), m.error_bound);
  m.chosen_model = pick.name;
  m.stiffness_scale = pick.stiffness_scale;
  m.quiescence.enabled = pick.quiescence_speed_fraction > 0.0;
  if (m.quiescence.enabled) {
    m.quiescence.speed_fraction = pick.quiescence_speed_fraction;
    m.quiescence.force_fraction = pick.quiescence_force_fraction;
  }
  m.auto_size.enabled = pick.auto_size;
  scene.numerics.rayleigh_fraction = pick.rayleigh_fraction;
  if (pick.bed_energy_ratio > 0.0) scene.stop.bed_energy_ratio = pick.bed_energy_ratio;
  std::ostringstream note;
  note << "model.error_bound " << m.error_bound << ": chose '" << pick.name << "' (stiffness × "
       << pick.stiffness_scale << ", dt = " << pick.rayleigh_fraction << " T_R, quiescence "
       << (m.quiescence.enabled ? "on" : "off") << ", auto-size " << (pick.auto_size ? "on" : "off")
       << ", stop.bed_energy_ratio " << scene.stop.bed_energy_ratio << "), measured "
       << pick.speedup << "x faster than the finest model with error " << pick.error
       << " on the small scene (docs/model.md)";
  m.warnings.push_back(note.str());
}

}  // namespace

void apply_model_reduction(SceneConfig& scene) {
  ModelReduction& m = scene.model;
  if (m.error_bound > 0.0) choose_from_catalogue(scene);
  scene.grain_material.youngs_modulus *= m.stiffness_scale;
  scene.projectile.material.youngs_modulus *= m.stiffness_scale;
  const SizingAdvice advice = advise_container(scene);
  m.recommended_container_diameter = advice.container_diameter;
  m.recommended_bed_depth = advice.bed_depth;
  if (m.auto_size.enabled) {
    apply_sizing(scene, advice);
  } else {
    m.warnings.insert(m.warnings.end(), advice.warnings.begin(), advice.warnings.end());
  }
}

}  // namespace crater
