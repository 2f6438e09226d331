// Everything one impact run produces; io/ writes it as H5MD + XDMF + summary.json.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "crater/core/vec3.hpp"

namespace crater {

// Projectile state sampled every outputs.kinematics_interval (t = 0 at first touch).
struct KinematicsSeries {
  std::vector<std::int64_t> step;
  std::vector<double> time;
  std::vector<Vec3> position;          // centre, m
  std::vector<Vec3> velocity;          // m/s
  std::vector<Vec3> acceleration;      // resultant force / m_p (gravity included), m/s²
  std::vector<Vec3> angular_velocity;  // rad/s
  std::vector<Vec3> contact_force;     // sum of grain contact forces, N
};

// A regular 2D grid of cell-centred values, row-major: value(i, j) = values[j * nx + i].
struct Grid2D {
  int nx = 0;
  int ny = 0;
  double origin_u = 0.0;  // lower corner of cell (0, 0) along the first axis
  double origin_v = 0.0;  // and along the second axis
  double cell = 0.0;      // square cells
};

// Granular temperature θ = |u'|²/3 on the vertical x–y plane through the projectile axis
// (cells one coarse-graining cell thick in z), one frame per outputs.field_interval.
struct TemperatureSlices {
  Grid2D grid;  // first axis x, second axis y
  double plane_z = 0.0;
  std::vector<std::int64_t> step;
  std::vector<double> time;
  std::vector<std::vector<double>> theta;  // m²/s²; cells without grains hold 0
  std::vector<std::vector<int>> grain_count;
};

// Free-surface height seen from above (top of the highest grain per column cell).
struct HeightMaps {
  Grid2D grid;                  // first axis x, second axis z
  std::vector<double> initial;  // m; NaN where a cell holds no grain
  std::vector<double> final;
};

// Azimuthal average of the final minus the initial height about the projectile axis.
struct CraterProfile {
  std::vector<double> radius;         // bin centres, m
  std::vector<double> height_change;  // m
  double centre_x = 0.0;  // the axis the rings are taken about: the projectile's final x, z (m)
  double centre_z = 0.0;
};

struct ImpactObservables {
  double impact_speed = 0.0;          // V_p, m/s
  double penetration_depth = 0.0;     // δ: bottom of the projectile below the surface at rest
  double max_depth = 0.0;             // deepest point of the projectile's bottom
  double crater_diameter = 0.0;       // D_c, rim-to-rim of the azimuthal profile
  double crater_diameter_zero = 0.0;  // D_0, where the height change crosses zero
  // The validation report's stated rules (diagnostics/crater_size.hpp, docs/engine.md):
  double crater_diameter_bounded = 0.0;         // D_c with the rim searched near the crater only
  double surface_settlement = 0.0;              // far-field height change (< 0: the surface sank)
  double crater_diameter_zero_far_field = 0.0;  // D_0 of the profile minus the settlement
  double crater_diameter_far_field = 0.0;       // bounded D_c of the profile minus the settlement
  double stopping_time = 0.0;                   // t_c: first touch to the first zero of V_y
  bool stopping_time_censored = false;          // V_y never reached zero: t_c is the record's end
  double stopping_time_90 = 0.0;                // robust: time to 90 % of the final depth
  double rest_time = 0.0;                       // robust: time until |V| < 1 % of V_p for good
  double rebound = 0.0;                         // Δy_rebound: rise from the deepest point to rest
  double peak_acceleration_g = 0.0;             // max of window-averaged a_y / g
  // The same for fixed windows, so that the window's effect on a_y,peak can be stated.
  double peak_acceleration_50us_g = 0.0;
  double peak_acceleration_100us_g = 0.0;
  double peak_acceleration_200us_g = 0.0;
  Vec3 revolution_angle = Vec3::Zero();  // ∫ω dt after touch, rad
  double revolution_angle_total = 0.0;   // ∫|ω| dt, rad
  bool came_to_rest = false;
};

struct RunStatistics {
  std::int64_t grains = 0;
  std::int64_t steps = 0;  // impact steps
  double time_step = 0.0;
  double simulated_time = 0.0;
  double wall_seconds = 0.0;  // impact phase
  double particle_steps_per_second = 0.0;
  double preparation_wall_seconds = 0.0;  // 0 when the bed was loaded
  std::int64_t neighbor_rebuilds = 0;
  double max_overlap_ratio = 0.0;  // largest δ_n / (smaller radius) during the impact
  int ranks = 1;
  double grain_imbalance = 1.0;    // largest rank's grain count over the mean, at the end
  double compute_imbalance = 1.0;  // largest rank's force + list time over the mean
  double cpu_seconds = 0.0;        // impact phase, summed over ranks
  std::string stop_reason;
};

// The model a run used (ModelReduction after it was applied), for the results.
struct ModelRecord {
  double stiffness_scale = 1.0;
  double grain_youngs_modulus = 0.0;
  double projectile_youngs_modulus = 0.0;
  double rayleigh_fraction = 0.0;  // the step over the Rayleigh time of the smallest grain
  bool quiescence = false;
  double awake_fraction = 1.0;
  bool auto_sized = false;
  double recommended_container_diameter = 0.0;
  double recommended_bed_depth = 0.0;
  std::string chosen_model;
  bool bed_relaxed_to_model = false;
  std::string rolling_model;     // contact_law.rolling
  std::string tangential_model;  // contact_law.tangential
};

struct ParticleSnapshot {
  std::int64_t step = 0;
  double time = 0.0;
  std::vector<std::int64_t> id;
  std::vector<Vec3> position;
  std::vector<Vec3> velocity;
  std::vector<double> radius;
};

struct RunResult {
  std::string engine_version;
  std::string spec_json;
  double packing_fraction = 0.0;  // bulk φ of the bed (central region, away from the surface)
  // φ under the impact point within two projectile diameters of the surface, top layer included
  // (diagnostics/solid_fraction.hpp, near_surface_packing_fraction), at the start of the impact.
  double packing_fraction_surface = 0.0;
  double bed_height = 0.0;  // surface minus bottom, m
  double container_diameter = 0.0;
  double projectile_diameter = 0.0;
  double projectile_mass = 0.0;
  KinematicsSeries kinematics;
  TemperatureSlices temperature;
  HeightMaps height_maps;
  CraterProfile crater_profile;
  std::vector<ParticleSnapshot> snapshots;  // at least the first and the last frame
  ImpactObservables observables;
  RunStatistics statistics;
  ModelRecord model;
  std::vector<std::string> warnings;
};

}  // namespace crater
