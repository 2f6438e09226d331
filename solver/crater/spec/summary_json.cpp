#include "crater/spec/summary_json.hpp"

#include <google/protobuf/util/json_util.h>

#include "crater/v1/summary.pb.h"

namespace crater {
namespace {

void fill_observables(const ImpactObservables& in, v1::RunSummary& out) {
  out.set_penetration_depth_m(in.penetration_depth);
  out.set_crater_diameter_m(in.crater_diameter);
  out.set_crater_diameter_zero_m(in.crater_diameter_zero);
  out.set_stopping_time_s(in.stopping_time);
  out.set_stopping_time_90_s(in.stopping_time_90);
  out.set_rest_time_s(in.rest_time);
  out.set_rebound_m(in.rebound);
  out.set_peak_acceleration_g(in.peak_acceleration_g);
  out.set_max_depth_m(in.max_depth);
  out.set_impact_speed_m_s(in.impact_speed);
  for (int axis = 0; axis < 3; ++axis) out.add_revolution_angle_rad(in.revolution_angle[axis]);
  out.set_revolution_angle_total_rad(in.revolution_angle_total);
  out.set_came_to_rest(in.came_to_rest);
}

void fill_statistics(const RunStatistics& in, v1::RunSummary& out) {
  out.set_grains(static_cast<std::int32_t>(in.grains));
  out.set_steps(static_cast<std::int32_t>(in.steps));
  out.set_time_step_s(in.time_step);
  out.set_simulated_time_s(in.simulated_time);
  out.set_wall_seconds(in.wall_seconds);
  out.set_preparation_wall_seconds(in.preparation_wall_seconds);
  out.set_particle_steps_per_second(in.particle_steps_per_second);
  out.set_neighbor_rebuilds(static_cast<std::int32_t>(in.neighbor_rebuilds));
  out.set_max_overlap_ratio(in.max_overlap_ratio);
  out.set_ranks(in.ranks);
  out.set_grain_imbalance(in.grain_imbalance);
  out.set_compute_imbalance(in.compute_imbalance);
  out.set_stop_reason(in.stop_reason);
  out.set_cpu_seconds(in.cpu_seconds);
}

void fill_model(const ModelRecord& in, v1::ModelUsed& out) {
  out.set_stiffness_scale(in.stiffness_scale);
  out.set_grain_youngs_modulus_pa(in.grain_youngs_modulus);
  out.set_projectile_youngs_modulus_pa(in.projectile_youngs_modulus);
  out.set_rayleigh_fraction(in.rayleigh_fraction);
  out.set_quiescence(in.quiescence);
  out.set_awake_fraction(in.awake_fraction);
  out.set_auto_sized(in.auto_sized);
  out.set_recommended_container_diameter_m(in.recommended_container_diameter);
  out.set_recommended_bed_depth_m(in.recommended_bed_depth);
  out.set_chosen_by_error_bound(in.chosen_model);
  out.set_bed_relaxed_to_model(in.bed_relaxed_to_model);
  out.set_rolling_model(in.rolling_model);
  out.set_tangential_model(in.tangential_model);
}

}  // namespace

v1::RunSummary summary_message(const RunResult& result) {
  v1::RunSummary summary;
  fill_observables(result.observables, summary);
  fill_statistics(result.statistics, summary);
  fill_model(result.model, *summary.mutable_model());
  summary.set_packing_fraction(result.packing_fraction);
  summary.set_bed_height_m(result.bed_height);
  summary.set_engine_version(result.engine_version);
  for (const std::string& warning : result.warnings) summary.add_warnings(warning);
  summary.set_container_diameter_m(result.container_diameter);
  summary.set_projectile_diameter_m(result.projectile_diameter);
  summary.set_projectile_mass_kg(result.projectile_mass);
  return summary;
}

std::string summary_json(const RunResult& result) {
  const v1::RunSummary summary = summary_message(result);

  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.always_print_primitive_fields = true;
  options.preserve_proto_field_names = true;
  std::string json;
  // Printing a plain message without Any fields cannot fail.
  (void)google::protobuf::util::MessageToJsonString(summary, &json, options);
  return json;
}

}  // namespace crater
