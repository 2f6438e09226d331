#include "server/launch/job_cost.hpp"

#include <algorithm>
#include <cmath>
#include <exception>

#include "crater/spec/spec_adapter.hpp"

namespace craterd {

double MaxParticleSteps(const crater::RunPlan& plan, bool prepares_bed, bool bed_only) {
  const crater::SceneConfig& scene = plan.scene;
  double simulated = bed_only ? 0.0 : scene.stop.max_time;
  if (prepares_bed) simulated += scene.bed.max_settle_time + 2.0 * scene.bed.relax_time;
  const auto grains = static_cast<double>(crater::size_range(scene.size_distribution).count);
  return grains * simulated / plan.time_step.time_step;
}

std::optional<double> MaxParticleSteps(const std::string& spec_json, bool prepares_bed,
                                       bool bed_only) {
  try {
    const crater::RunPlan plan = crater::resolve(crater::scene_from_json(spec_json));
    if (!(plan.time_step.time_step > 0.0)) return std::nullopt;
    return MaxParticleSteps(plan, prepares_bed, bed_only);
  } catch (const std::exception&) {  // the solver will report the spec's problem itself
    return std::nullopt;
  }
}

int TimeLimitMinutes(const TimeLimitPolicy& policy, std::optional<double> particle_steps) {
  double minutes = policy.default_minutes;
  if (policy.particle_steps_per_second > 0 && particle_steps) {
    minutes += std::ceil(*particle_steps / policy.particle_steps_per_second / 60.0);
  }
  return static_cast<int>(std::clamp(minutes, 1.0, static_cast<double>(policy.max_minutes)));
}

}  // namespace craterd
