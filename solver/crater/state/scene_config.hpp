// Plain C++ description of one impact scene. The solver works only on these types; the
// protobuf spec (proto/crater/v1/scene.proto) is converted by spec/spec_adapter.hpp.
// SI units throughout; frame of PHYSICS.md (y up, origin at the centre of the bed surface).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include "crater/contact/contact_sub_models.hpp"
#include "crater/contact/material.hpp"
#include "crater/core/vec3.hpp"

namespace crater {

// One diameter class of the polydisperse bed (paper's Table I).
struct SizeClass {
  double diameter = 0.0;   // m
  std::int64_t count = 0;  // grains inserted before trimming
};

struct Container {
  double diameter = 0.125;  // inner diameter of the steel cylinder (m)
  double height = 0.2;      // wall height; grains are inserted below it (m)
};

// Which grains the trim deletes above its plane (bed_trim.hpp, trim_to_flat).
enum class TrimRule {
  kCentres,      // whose centre lies above the plane: the paper's text, LIGGGHTS' delete_atoms
  kWholeGrains,  // any part of which reaches above the plane
};

struct BedPreparation {
  std::uint64_t seed = 1;
  double insertion_packing_fraction = 0.3;  // solid fraction of the random cloud before it falls
  double settling_friction = 0.52;          // μ_gg while settling: sets φ (lower → denser)
  // Settled when the mean kinetic energy per grain falls below this fraction of m̄ g d̄.
  double settle_energy_ratio = 1e-4;
  double max_settle_time = 2.0;          // s of simulated time before settling gives up
  double relax_time = 0.01;              // s of relaxation with the true friction restored
  bool trim = true;                      // delete grains above the lowest flat height
  double target_packing_fraction = 0.0;  // 0: none; else a warning when missed by > 0.01
  // Grain moduli × this while pouring, settling and trimming (a √(1/s) longer step); the moduli
  // then rise to the true ones in stages (bed_preparation.cpp, stiffened). 1: the true moduli.
  double settling_stiffness_scale = 1.0;
  // Diameter of the central insertion column (m); 0: the container's (a pour when narrower).
  double insertion_diameter = 0.0;
  // The pour's, settle's, trim's and relaxations' step over the smallest grain's Rayleigh time;
  // 0: the scene's numerics (the impact's step).
  double rayleigh_fraction = 0.0;
  TrimRule trim_rule = TrimRule::kCentres;
  // The trim's plane this many mean grain diameters below the lowest column top.
  double trim_depth = 0.0;
};

struct Projectile {
  double diameter = 0.015;
  Material material{2e10, 0.3, 7865.0};  // the paper's steel, E reduced 10×
  double drop_height = 0.1;   // h: free fall of the projectile's bottom to the surface (m)
  double impact_speed = 0.0;  // V_p (m/s); when > 0 it overrides drop_height
  Vec3 spin = Vec3::Zero();   // initial angular velocity (rad/s)
  // Horizontal offset (m) of the point struck from the container's axis; not a bed setting.
  double impact_x = 0.0;
  double impact_z = 0.0;
};

struct Numerics {
  double time_step = 0.0;          // s; 0: use rayleigh_fraction
  double rayleigh_fraction = 0.1;  // dt = fraction × Rayleigh time of the smallest grain
  double skin_fraction = 0.1;      // Verlet skin as a fraction of the largest grain diameter
  double gravity = 9.81;           // m/s², along −y
  // Blow-up when any overlap exceeds this × smaller radius. Soft (E-reduced) grains struck at
  // metres per second legitimately reach 15–20 %; unstable steps pass 100 % within a few steps.
  double max_overlap_fraction = 0.4;
  // Wall seconds between checkpoints (taken at the next list rebuild); 0: none.
  double checkpoint_interval = 600.0;
  // The impact's thick skin of grains near the projectile or fast, as a multiple of the skin
  // (SimulationSettings::hot_skin_factor); 1: one skin for all. The default 4 (0.4.0) is
  // docs/performance.md's "The choice of f"; a spec that leaves it unset on a skin too thick for 4
  // gets the cells' limit, 1 + 1/skin_fraction (spec_adapter.cpp).
  double hot_skin_factor = kDefaultHotSkinFactor;
  static constexpr double kDefaultHotSkinFactor = 4.0;
};

struct Outputs {
  double kinematics_interval = 1e-5;  // s between stored projectile samples
  double field_interval = 1e-3;       // s between granular-temperature slices
  double field_cell_size = 0.0;       // m; 0: 3 mean grain diameters
  double height_map_cell_size = 0.0;  // m; 0: 2 mean grain diameters
  double acceleration_window = 5e-5;  // s; boxcar window for a_y,peak
  double progress_interval = 5e-3;    // s of simulated time between progress lines
  double frame_interval = 0.0;        // s between particle frames; 0: first and last only
};

struct StopCriteria {
  double max_time = 0.2;           // s after first touch
  double rest_speed = 0.0;         // m/s; 0: 1 % of V_p
  double rest_duration = 2e-3;     // s the projectile must stay below rest_speed
  double bed_energy_ratio = 1e-3;  // and bed KE below this × K_v of the projectile
};

// Far-field quiescence (docs/model.md): slow, force-balanced grains sleep until a fast
// neighbour or the projectile wakes them.
struct Quiescence {
  bool enabled = false;
  double speed_fraction = 1e-3;   // sleep/wake speed as a fraction of V_p
  std::int64_t quiet_steps = 50;  // steps a grain stays slow before it sleeps
  double force_fraction = 0.1;    // sleep below / wake above this net force over m g
};

// Container and bed sized from the expected crater (model/auto_sizing.hpp).
struct AutoSize {
  bool enabled = false;
  double diameter_margin =
      1.5;  // container diameter over the expected D_c (the paper: 1.76 at h = 1 m)
  double depth_margin = 1.0;      // bed depth below the expected δ, in projectile diameters
  double repose_friction = 0.52;  // μ_rep of the correlations
};

// Model reductions: each is off by default (docs/model.md measures what each costs).
struct ModelReduction {
  double stiffness_scale = 1.0;  // applied to the grain and projectile moduli by resolve()
  Quiescence quiescence;
  AutoSize auto_size;
  double error_bound = 0.0;  // > 0: choose the knobs from the measured catalogue
};

struct SceneConfig {
  std::string name = "scene";
  Material grain_material{1e8, 0.3, 2600.0};
  Material wall_material{2e11, 0.3, 7865.0};
  PairCoefficients grain_grain{0.6, 0.52, 0.3};
  PairCoefficients grain_projectile{0.6, 0.5, 0.05};
  PairCoefficients grain_wall{0.6, 0.5, 0.05};
  ContactSubModels contact_law;  // forms of the tangential and rolling laws (LIGGGHTS' by default)
  std::vector<SizeClass> size_distribution;
  Container container;
  BedPreparation bed;
  Projectile projectile;
  Numerics numerics;
  Outputs outputs;
  StopCriteria stop;
  ModelReduction model;
  std::string spec_json;  // the submitted spec, stored verbatim in results
};

// V_p: projectile.impact_speed when given, else the free-fall speed from drop_height.
inline double impact_speed_of(const SceneConfig& s) {
  return s.projectile.impact_speed > 0.0
             ? s.projectile.impact_speed
             : std::sqrt(2.0 * s.numerics.gravity * s.projectile.drop_height);
}

// The smallest and largest diameters of a size distribution and its number of grains (d_min is
// +∞ and d_max 0 for an empty one, which validation refuses).
struct SizeRange {
  double d_min = INFINITY;
  double d_max = 0.0;
  std::int64_t count = 0;
};
inline SizeRange size_range(const std::vector<SizeClass>& classes) {
  SizeRange r;
  for (const SizeClass& c : classes) {
    r.d_min = std::min(r.d_min, c.diameter);
    r.d_max = std::max(r.d_max, c.diameter);
    r.count += c.count;
  }
  return r;
}

// Σ count × π d³/6 over the size distribution: the solid volume the bed is made of.
inline double total_grain_volume(const SceneConfig& s) {
  double v = 0.0;
  for (const SizeClass& c : s.size_distribution) {
    v += static_cast<double>(c.count) * std::numbers::pi * std::pow(c.diameter, 3) / 6.0;
  }
  return v;
}

// Diameter of the column the random cloud is inserted in: bed.insertion_diameter, or the
// container's when it is 0.
inline double insertion_column_diameter(const SceneConfig& s) {
  return s.bed.insertion_diameter > 0.0 ? s.bed.insertion_diameter : s.container.diameter;
}

}  // namespace crater
