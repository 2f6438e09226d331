// The one adapter between the public protobuf spec (crater.v1.SceneSpec, JSON mapping) and the
// solver's plain SceneConfig. Everything else in the engine sees only SceneConfig; what the
// engine runs of it (model reductions, time step, settings) is resolve()'s (run_plan.hpp).
#pragma once

#include <string>

#include "crater/admission/scene_validation.hpp"
#include "crater/state/scene_config.hpp"

namespace crater {

// Parses a SceneSpec in protobuf's JSON mapping (unknown fields are refused), fills a
// SceneConfig (absent fields keep its defaults; fractions become integer counts summing to
// total_count), stores the JSON text verbatim in spec_json and validates the result once: the
// scene the user asked for, before any model reduction. Throws SpecError naming the field (""
// when the JSON itself is malformed). A scene is admitted when resolve() accepts it too.
SceneConfig scene_from_json(const std::string& json);

// scene_from_json on a file's contents; SpecError messages are prefixed with the path.
SceneConfig load_scene_file(const std::string& path);

// Canonical compact JSON of the parts of a scene that define its prepared bed: grain and wall
// materials, grain–grain and grain–wall coefficients, the size distribution as counts, the
// container, the bed preparation and the time-step/skin/gravity numerics. The projectile,
// outputs and stop criteria are not part of it, so a sweep over h or spin shares one bed.
std::string bed_spec_key(const SceneConfig& config);

// The grain Young's modulus a bed_spec_key JSON names; 0 when it names none or is not JSON.
double bed_grain_youngs_modulus(const std::string& bed_spec_json);
// The contact law a bed was prepared with, from its bed-spec JSON; beds written before the law
// was part of the bed spec ran angle_spring rolling and the capped spring + dashpot.
ContactSubModels bed_contact_law(const std::string& bed_spec_json);

// FNV-1a 64 of bed_spec_key, as 16 lowercase hex digits: the prepared-bed identifier.
std::string bed_spec_hash(const SceneConfig& config);

}  // namespace crater
