// A settled, trimmed bed ready for impacts: grains with all their contact histories.
// Saved by io/bed_file.hpp so impacts that share a bed spec reuse it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "crater/contact/contact_history.hpp"
#include "crater/state/particles.hpp"
#include "crater/state/scene_config.hpp"

namespace crater {

// One grain–grain contact's history, keyed by the grains' global ids (id_a < id_b), so it
// does not depend on storage order, neighbour lists or rank count.
struct PairContactRecord {
  std::int64_t id_a = 0;
  std::int64_t id_b = 0;
  ContactHistory history;
};

struct PreparedBed {
  Particles grains;                         // positions relative to the surface centre
  std::vector<PairContactRecord> contacts;  // active grain–grain histories
  Container container;
  double bottom_height = 0.0;        // y of the container bottom (negative: below the surface)
  double packing_fraction = 0.0;     // φ measured in the central region
  double settled_time = 0.0;         // simulated time spent preparing (s)
  std::int64_t inserted_grains = 0;  // before trimming
  std::string bed_spec_json;         // the part of the spec that defines the bed
  // E of the grains it was prepared with (0: unknown). An impact with other moduli (a reduced
  // or finer model on a shared bed) relaxes the bed at its own moduli first.
  double grain_youngs_modulus = 0.0;
  // The contact law it was settled and relaxed with. An impact with another law relaxes the bed
  // with its own first (and drops the rolling histories when their kind differs: an angle for
  // angle_spring, a torque for the EPSD forms).
  ContactSubModels contact_law;
};

}  // namespace crater
