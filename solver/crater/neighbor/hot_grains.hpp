// Which grains get the thick skin of the neighbour list during an impact (NeighborList::
// set_hot_grains). With one skin for all, the fastest grain decides when the whole list is
// rebuilt: in the impact's first milliseconds the few hundred grains the projectile pushes rebuild
// 10^6 grains' list every ~20 steps (docs/performance.md, "Cost against N"). A grain is hot at a
// build if it is already fast, or close enough to the projectile to be made fast before the next
// build:
//   - faster than the fastest body / factor (a cold grain slower than that uses up its half skin
//     no sooner than the fastest body uses up a hot grain's, factor times thicker), or
//   - its centre within R_p + r_i + shell of the projectile's (shell: the hot skin plus two of the
//     largest grains, the layers the projectile reaches and pushes before the next build).
// Every rank flags its owned grains (Simulation::choose_hot_grains) and its ghosts arrive with
// their owners' flags (Particles::hot_skin), so a pair that two ranks list has the same reach on
// both.
#pragma once

#include <cstdint>
#include <vector>

#include "crater/state/particles.hpp"
#include "crater/state/projectile.hpp"

namespace crater {

struct HotGrainRule {
  double speed_threshold = 0.0;  // |v| above which a grain is hot
  Vec3 center = Vec3::Zero();    // the projectile's centre
  double reach = -1.0;           // R_p + shell: hot when |x - center| < reach + r_i
};

// The rule for a build: the speed threshold from the fastest body over all ranks (`fastest`,
// the projectile included), the shell from the hot skin and the largest grain radius.
HotGrainRule hot_grain_rule(const ProjectileState& projectile, double fastest, double factor,
                            double hot_skin, double largest_radius);

// One flag per entry of `grains` (the Simulation calls it with the ghosts dropped).
std::vector<std::uint8_t> hot_grain_flags(const Particles& grains, const HotGrainRule& rule);

// The fastest owned grain's speed, or the projectile's if faster.
double fastest_speed(const Particles& grains, const ProjectileState& projectile);

}  // namespace crater
