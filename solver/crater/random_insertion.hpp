// Random non-overlapping insertion of the size distribution into the cylinder (the paper's
// "randomly arranged in space"): random sequential addition, largest grains first, into a
// column whose height gives the requested insertion packing fraction. The column is the
// container, or a narrower central one (bed.insertion_diameter) to pour a pile.
#pragma once

#include <cstdint>

#include "crater/state/particles.hpp"
#include "crater/state/scene_config.hpp"

namespace crater {

// Grains at rest with ids 0..N−1, above a bottom at y = 0, inside the insertion column (radius
// insertion_column_diameter/2 about the container's axis).
// Throws std::runtime_error if they cannot be placed below the container's height.
Particles insert_random_grains(const SceneConfig& scene);

// Height of the insertion column for the requested packing fraction.
double insertion_height(const SceneConfig& scene);

}  // namespace crater
