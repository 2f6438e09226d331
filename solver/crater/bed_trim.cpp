#include "crater/bed_trim.hpp"

#include <algorithm>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "crater/diagnostics/height_map.hpp"
#include "crater/simulation/run_accounting.hpp"

namespace crater {

using bed_steps::Clock;
using bed_steps::seconds_since;

bool kept_by_trim(TrimRule rule, double y, double r, double plane) {
  return rule == TrimRule::kWholeGrains ? y + r <= plane : y <= plane;
}

void trim_to_flat(Simulation& sim, const SceneConfig& scene, const ProgressCallback& progress,
                  Clock::time_point t0, BedPreparationReport& rep) {
  const GrainStatistics s = grain_statistics(sim);
  rep.trim_height = lowest_column_top(sim.grains(), 0.5 * scene.container.diameter, 2.0 * s.d_mean,
                                      s.d_max, sim.comm()) -
                    scene.bed.trim_depth * s.d_mean;
  const Particles& grains = sim.grains();
  std::vector<bool> keep(grains.owned());
  for (std::size_t i = 0; i < keep.size(); ++i) {
    keep[i] = kept_by_trim(scene.bed.trim_rule, grains.position[i].y(), grains.radius[i],
                           rep.trim_height);
  }
  rep.trimmed_grains =
      sim.comm().sum(static_cast<std::int64_t>(std::count(keep.begin(), keep.end(), false)));
  if (rep.trimmed_grains == sim.comm().sum(static_cast<std::int64_t>(keep.size()))) {
    std::ostringstream m;
    m << "bed.trim_depth: the trim's plane (y = " << rep.trim_height
      << " m) lies below every grain: a shallower trim_depth leaves a bed";
    throw std::runtime_error(m.str());
  }
  sim.keep_grains(keep);
  if (progress) {
    std::ostringstream m;
    m << "trimmed " << rep.trimmed_grains << " grains above y = " << rep.trim_height << " m";
    progress({"trim", sim.step_count(), sim.time(), seconds_since(t0), -1.0, m.str()});
  }
}

}  // namespace crater
