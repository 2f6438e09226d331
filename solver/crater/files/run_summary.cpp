#include "crater/files/run_summary.hpp"

#include "crater/files/h5md_units.hpp"

namespace crater {
namespace {

using namespace crater::units;  // H5MD unit strings

void add_observables(const ImpactObservables& o, std::vector<SummaryEntry>& out) {
  out.push_back({"penetration_depth_m", o.penetration_depth, kMetre});
  out.push_back({"crater_diameter_m", o.crater_diameter, kMetre});
  out.push_back({"crater_diameter_zero_m", o.crater_diameter_zero, kMetre});
  out.push_back({"stopping_time_s", o.stopping_time, kSecond});
  out.push_back({"stopping_time_90_s", o.stopping_time_90, kSecond});
  out.push_back({"rest_time_s", o.rest_time, kSecond});
  out.push_back({"rebound_m", o.rebound, kMetre});
  // In units of the run's gravity: a ratio, no H5MD unit.
  out.push_back({"peak_acceleration_g", o.peak_acceleration_g, nullptr});
  out.push_back({"max_depth_m", o.max_depth, kMetre});
  out.push_back({"impact_speed_m_s", o.impact_speed, kSpeed});
  const Vec3& angle = o.revolution_angle;
  out.push_back(
      {"revolution_angle_rad", std::vector<double>{angle.x(), angle.y(), angle.z()}, kRadian});
  out.push_back({"revolution_angle_total_rad", o.revolution_angle_total, kRadian});
  out.push_back({"came_to_rest", o.came_to_rest, nullptr});
  // The validation report's stated rules (issue 26); the fields above keep their meaning.
  out.push_back({"crater_diameter_bounded_m", o.crater_diameter_bounded, kMetre});
  out.push_back({"surface_settlement_m", o.surface_settlement, kMetre});
  out.push_back({"crater_diameter_zero_far_field_m", o.crater_diameter_zero_far_field, kMetre});
  out.push_back({"crater_diameter_far_field_m", o.crater_diameter_far_field, kMetre});
  out.push_back({"stopping_time_censored", o.stopping_time_censored, nullptr});
  out.push_back({"peak_acceleration_50us_g", o.peak_acceleration_50us_g, nullptr});
  out.push_back({"peak_acceleration_100us_g", o.peak_acceleration_100us_g, nullptr});
  out.push_back({"peak_acceleration_200us_g", o.peak_acceleration_200us_g, nullptr});
}

void add_statistics(const RunStatistics& s, std::vector<SummaryEntry>& out) {
  out.push_back({"grains", s.grains, nullptr});
  out.push_back({"steps", s.steps, nullptr});
  out.push_back({"time_step_s", s.time_step, kSecond});
  out.push_back({"simulated_time_s", s.simulated_time, kSecond});
  out.push_back({"wall_seconds", s.wall_seconds, kSecond});
  out.push_back({"preparation_wall_seconds", s.preparation_wall_seconds, kSecond});
  out.push_back({"particle_steps_per_second", s.particle_steps_per_second, kPerSecond});
  out.push_back({"neighbor_rebuilds", s.neighbor_rebuilds, nullptr});
  out.push_back({"stop_reason", s.stop_reason, nullptr});
}

void add_model(const ModelRecord& m, std::vector<SummaryEntry>& out) {
  out.push_back({"model.stiffness_scale", m.stiffness_scale, nullptr});
  out.push_back({"model.grain_youngs_modulus_pa", m.grain_youngs_modulus, kPascal});
  out.push_back({"model.projectile_youngs_modulus_pa", m.projectile_youngs_modulus, kPascal});
  out.push_back({"model.rayleigh_fraction", m.rayleigh_fraction, nullptr});
  out.push_back({"model.quiescence", m.quiescence, nullptr});
  out.push_back({"model.awake_fraction", m.awake_fraction, nullptr});
  out.push_back({"model.auto_sized", m.auto_sized, nullptr});
  out.push_back(
      {"model.recommended_container_diameter_m", m.recommended_container_diameter, kMetre});
  out.push_back({"model.recommended_bed_depth_m", m.recommended_bed_depth, kMetre});
  out.push_back({"model.chosen_by_error_bound", m.chosen_model, nullptr});
  out.push_back({"model.bed_relaxed_to_model", m.bed_relaxed_to_model, nullptr});
  out.push_back({"model.rolling_model", m.rolling_model, nullptr});
  out.push_back({"model.tangential_model", m.tangential_model, nullptr});
}

}  // namespace

std::vector<SummaryEntry> summary_entries(const RunResult& result) {
  std::vector<SummaryEntry> out;
  add_observables(result.observables, out);
  out.push_back({"packing_fraction", result.packing_fraction, nullptr});
  out.push_back({"bed_height_m", result.bed_height, kMetre});
  add_statistics(result.statistics, out);
  out.push_back({"engine_version", result.engine_version, nullptr});
  out.push_back({"warnings", result.warnings, nullptr});
  out.push_back({"container_diameter_m", result.container_diameter, kMetre});
  out.push_back({"projectile_diameter_m", result.projectile_diameter, kMetre});
  out.push_back({"projectile_mass_kg", result.projectile_mass, kKilogram});
  const RunStatistics& s = result.statistics;
  out.push_back({"max_overlap_ratio", s.max_overlap_ratio, nullptr});
  out.push_back({"ranks", static_cast<std::int64_t>(s.ranks), nullptr});
  out.push_back({"grain_imbalance", s.grain_imbalance, nullptr});
  out.push_back({"compute_imbalance", s.compute_imbalance, nullptr});
  add_model(result.model, out);
  out.push_back({"cpu_seconds", s.cpu_seconds, kSecond});
  out.push_back({"packing_fraction_surface", result.packing_fraction_surface, nullptr});
  return out;
}

}  // namespace crater
