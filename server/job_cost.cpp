#include "server/job_cost.hpp"

#include <algorithm>
#include <cmath>
#include <exception>

#include "crater/spec/spec_adapter.hpp"
#include "crater/time_step.hpp"

namespace craterd {

std::optional<double> MaxParticleSteps(const std::string& spec_json, bool prepares_bed,
                                       bool bed_only) {
  try {
    const crater::SceneConfig scene = crater::scene_from_json(spec_json);
    // The solver's own choice, so that the estimate follows any change to it.
    const double dt = crater::choose_time_step(scene, crater::impact_speed_of(scene)).time_step;
    double simulated = bed_only ? 0.0 : scene.stop.max_time;
    if (prepares_bed) simulated += scene.bed.max_settle_time + 2.0 * scene.bed.relax_time;
    double grains = 0;
    for (const auto& size_class : scene.size_distribution)
      grains += static_cast<double>(size_class.count);
    if (!(dt > 0.0)) return std::nullopt;
    return grains * simulated / dt;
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
