#include "crater/model/auto_sizing.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

#include "crater/admission/scene_validation.hpp"

namespace crater {

namespace {

double cross_section(double diameter) { return std::numbers::pi * diameter * diameter / 4.0; }

double settled_fraction(const SceneConfig& scene) {
  return scene.bed.target_packing_fraction > 0.0 ? scene.bed.target_packing_fraction
                                                 : kAssumedSettledFraction;
}

std::string mm(double metres) {
  std::ostringstream o;
  o.precision(4);
  o << 1e3 * metres << " mm";
  return o.str();
}

}  // namespace

double estimated_bed_depth(const SceneConfig& scene) {
  return total_grain_volume(scene) / settled_fraction(scene) /
         cross_section(scene.container.diameter);
}

SizingAdvice advise_container(const SceneConfig& scene) {
  const AutoSize& a = scene.model.auto_size;
  ImpactCorrelationInput in;
  in.projectile_diameter = scene.projectile.diameter;
  in.projectile_density = scene.projectile.material.density;
  in.grain_density = scene.grain_material.density;
  in.repose_friction = a.repose_friction;
  in.impact_speed = impact_speed_of(scene);
  in.drop_height = in.impact_speed * in.impact_speed / (2.0 * scene.numerics.gravity);
  in.gravity = scene.numerics.gravity;
  SizingAdvice advice;
  try {
    advice.crater = expected_crater(in);
  } catch (const std::domain_error& e) {
    // Outside the correlations' domain (absurdly small densities, diameter or gravity): no
    // advice, which auto-sizing needs; without it the scene's own checks judge it.
    if (a.enabled) {
      const std::string field = "model.auto_size.enabled";
      throw SpecError(field, field + ": the crater correlations cannot size this scene (" +
                                 e.what() +
                                 "); check the densities, projectile.diameter and "
                                 "numerics.gravity, or size the container yourself");
    }
    advice.estimated_bed_depth = estimated_bed_depth(scene);
    return advice;
  }
  advice.container_diameter = a.diameter_margin * advice.crater.diameter_uehara;
  advice.bed_depth = advice.crater.depth() + a.depth_margin * scene.projectile.diameter;
  advice.estimated_bed_depth = estimated_bed_depth(scene);
  if (scene.container.diameter < advice.container_diameter) {
    advice.warnings.push_back("container.diameter " + mm(scene.container.diameter) +
                              " is narrower than " + mm(advice.container_diameter) +
                              " (model.auto_size.diameter_margin × the expected crater diameter " +
                              mm(advice.crater.diameter_uehara) +
                              ", Uehara): the wall may shape the crater");
  }
  if (advice.estimated_bed_depth < advice.bed_depth) {
    advice.warnings.push_back("the bed will be about " + mm(advice.estimated_bed_depth) +
                              " deep, less than " + mm(advice.bed_depth) + " (the expected depth " +
                              mm(advice.crater.depth()) +
                              " + model.auto_size.depth_margin projectile diameters): the bottom "
                              "may stop the projectile; "
                              "add grains (size_distribution counts) or enable model.auto_size");
  }
  return advice;
}

void apply_sizing(SceneConfig& scene, const SizingAdvice& advice) {
  const double volume_now = cross_section(scene.container.diameter) * advice.estimated_bed_depth;
  const double volume_new = cross_section(advice.container_diameter) * advice.bed_depth;
  const double factor = volume_new / volume_now;
  for (SizeClass& c : scene.size_distribution) {
    c.count = std::max<std::int64_t>(1, std::llround(static_cast<double>(c.count) * factor));
  }
  scene.container.diameter = advice.container_diameter;
  // The insertion cloud must still fit below the wall's top (5 % spare).
  const double cloud = total_grain_volume(scene) / scene.bed.insertion_packing_fraction /
                       cross_section(insertion_column_diameter(scene));
  scene.container.height = std::max(scene.container.height, 1.05 * cloud);
}

}  // namespace crater
