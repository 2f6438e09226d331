#include "crater/admission/scene_validation.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <numbers>
#include <string_view>

#include "crater/admission/time_step.hpp"
#include "crater/contact/contact_forms.hpp"
#include "crater/core/interval.hpp"

namespace crater {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMaxSpeed = 1000.0;         // m/s, impact speed and rest speed
constexpr double kMaxSpin = 1e5;             // rad/s
constexpr double kMaxSimulatedTime = 100.0;  // s; caps runaway settings (1e8 steps at 1 µs)
constexpr std::size_t kMaxNameLength = 200;

std::string describe(const Interval& range, std::string_view unit) {
  std::string text("in ");
  text.append(interval_text(range));
  if (!unit.empty()) text.append(" ").append(unit);
  return text;
}

[[noreturn]] void fail(std::string_view field, std::string_view problem) {
  std::string name(field);
  throw SpecError(name, name + ": " + std::string(problem));
}

void check(std::string_view field, double value, const Interval& range, std::string_view unit,
           std::string_view note = {}) {
  if (range.contains(value)) return;
  std::string problem = "must be " + describe(range, unit);
  if (!note.empty()) problem += " (" + std::string(note) + ")";
  fail(field, problem + ", got " + format_spec_number(value));
}

void check_count(std::string_view field, std::int64_t value, std::int64_t lo, std::int64_t hi) {
  if (value >= lo && value <= hi) return;
  fail(field, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                  std::to_string(value));
}

void validate_name(const std::string& name) {
  if (name.empty()) fail("name", "must not be empty");
  if (name.size() > kMaxNameLength) {
    fail("name", "must be at most " + std::to_string(kMaxNameLength) + " bytes, got " +
                     std::to_string(name.size()));
  }
  // Names end up in logs, job listings and file attributes: keep them on one line.
  for (const char c : name) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      fail("name", "must not contain control characters (newline, tab, ...)");
    }
  }
}

void validate_material(const std::string& prefix, const Material& m) {
  check(prefix + ".youngs_modulus", m.youngs_modulus, Interval::left_open(0, 1e13), "Pa");
  check(prefix + ".poisson_ratio", m.poisson_ratio, Interval::open(-1, 0.5), "");
  check(prefix + ".density", m.density, Interval::left_open(0, 1e5), "kg/m^3");
}

void validate_coefficients(const std::string& prefix, const PairCoefficients& c) {
  check(prefix + ".restitution", c.restitution, Interval::left_open(0, 1), "");
  check(prefix + ".friction", c.friction, Interval::closed(0, 10), "");
  check(prefix + ".rolling_friction", c.rolling_friction, Interval::closed(0, 1), "");
}

void validate_container(const Container& c) {
  check("container.diameter", c.diameter, Interval::left_open(0, 100), "m");
  check("container.height", c.height, Interval::left_open(0, 100), "m");
}

void validate_size_distribution(const SceneConfig& config) {
  const auto& classes = config.size_distribution;
  if (classes.empty()) fail("size_distribution", "must list at least one size class");
  const double max_diameter = config.container.diameter / 4.0;
  std::int64_t total = 0;
  for (std::size_t i = 0; i < classes.size(); ++i) {
    const std::string prefix = "size_distribution[" + std::to_string(i) + "]";
    check(prefix + ".diameter", classes[i].diameter, Interval::left_open(0, max_diameter), "m",
          "at most container.diameter / 4");
    check_count(prefix + ".count", classes[i].count, 1, kMaxSceneGrains);
    total += classes[i].count;  // cannot overflow: each term is at most kMaxSceneGrains
  }
  if (total > kMaxSceneGrains) {
    fail("size_distribution", "must hold at most " + std::to_string(kMaxSceneGrains) +
                                  " grains in total, got " + std::to_string(total));
  }
}

void validate_bed(const BedPreparation& bed) {
  check("bed.insertion_packing_fraction", bed.insertion_packing_fraction,
        Interval::left_open(0, 0.45), "", "a loose random cloud");
  check("bed.settling_friction", bed.settling_friction, Interval::closed(0, 10), "");
  check("bed.settle_energy_ratio", bed.settle_energy_ratio, Interval::open(0, 1), "");
  check("bed.max_settle_time", bed.max_settle_time, Interval::left_open(0, kMaxSimulatedTime), "s");
  check("bed.relax_time", bed.relax_time, Interval::closed(0, kMaxSimulatedTime), "s",
        "0: no relaxation");
  // 0.74 ≈ π/√18, the densest packing of equal spheres.
  check("bed.target_packing_fraction", bed.target_packing_fraction, Interval::closed(0, 0.74), "",
        "0: none");
  check("bed.settling_stiffness_scale", bed.settling_stiffness_scale, Interval::closed(0.01, 1), "",
        "1: settle at the true moduli");
  if (bed.rayleigh_fraction != 0.0) {
    check("bed.rayleigh_fraction", bed.rayleigh_fraction,
          Interval::left_open(0, kMaxRayleighFraction), "", "absent: numerics' step");
  }
  check("bed.trim_depth", bed.trim_depth, Interval::closed(0, 5), "mean grain diameters",
        "0: the lowest column top");
  if (bed.settling_stiffness_scale < 1.0 && bed.relax_time <= 0.0) {
    fail("bed.relax_time",
         "must be > 0 when bed.settling_stiffness_scale < 1 (the bed relaxes at "
         "the true moduli for relax_time), got 0");
  }
}

// A narrower insertion column pours a pile; it must still hold the largest grain.
void validate_insertion_column(const SceneConfig& config) {
  const double d = config.bed.insertion_diameter;
  if (d == 0.0) return;
  double largest = 0.0;
  for (const SizeClass& c : config.size_distribution) largest = std::max(largest, c.diameter);
  check("bed.insertion_diameter", d, Interval::closed(largest, config.container.diameter), "m",
        "0: the container's; else from the largest grain diameter to container.diameter");
}

// The random insertion cloud (grain volume / insertion_packing_fraction) must fit below the
// container's rim, else the bed cannot even be built.
void validate_fit(const SceneConfig& config) {
  const double grain_volume = total_grain_volume(config);
  const double column = insertion_column_diameter(config);
  const double area = std::numbers::pi * column * column / 4;
  const double needed = grain_volume / config.bed.insertion_packing_fraction / area;
  if (config.container.height >= needed) return;
  fail("container.height",
       "must be >= " + format_bound(needed) + " m to hold the insertion cloud (grain volume " +
           format_bound(grain_volume) + " m^3 / bed.insertion_packing_fraction " +
           format_spec_number(config.bed.insertion_packing_fraction) +
           " over the insertion column's cross-section), got " +
           format_spec_number(config.container.height));
}

double rayleigh_time(const Material& material, double diameter) {
  const double shear_modulus = material.youngs_modulus / (2.0 * (1.0 + material.poisson_ratio));
  return std::numbers::pi * (diameter / 2.0) * std::sqrt(material.density / shear_modulus) /
         (0.1631 * material.poisson_ratio + 0.8766);
}

void validate_numerics(const SceneConfig& config) {
  const Numerics& n = config.numerics;
  check("numerics.gravity", n.gravity, Interval::left_open(0, 1000), "m/s^2");
  check("numerics.rayleigh_fraction", n.rayleigh_fraction, Interval::left_open(0, 1), "");
  check("numerics.skin_fraction", n.skin_fraction, Interval::left_open(0, 1), "");
  check("numerics.max_overlap_fraction", n.max_overlap_fraction, Interval::open(0, 1), "");
  check("numerics.checkpoint_interval", n.checkpoint_interval, Interval::closed(0, 1e6), "s",
        "0: no checkpoints");
  // The hot grains' pairs are searched two cells out (NeighborList::hot_pairs).
  check("numerics.hot_skin_factor", n.hot_skin_factor, Interval::closed(1, 1 + 1 / n.skin_fraction),
        "", "1: one skin for all; at most 1 + 1/skin_fraction");
  // A step as long as the Rayleigh time of the smallest grain is unstable for certain.
  const double smallest = size_range(config.size_distribution).d_min;
  // Against the moduli the run will use (model.stiffness_scale, validated before).
  Material effective = config.grain_material;
  effective.youngs_modulus *= config.model.stiffness_scale;
  const double rayleigh = rayleigh_time(effective, smallest);
  check("numerics.time_step", n.time_step, Interval::right_open(0, rayleigh), "s",
        "0: derived; below the Rayleigh time of the smallest grain, " + format_bound(rayleigh) +
            " s");
}

void validate_projectile(const SceneConfig& config) {
  const Projectile& p = config.projectile;
  check("projectile.diameter", p.diameter, Interval::open(0, config.container.diameter), "m",
        "smaller than container.diameter");
  const double max_drop = kMaxSpeed * kMaxSpeed / (2.0 * config.numerics.gravity);
  check("projectile.drop_height", p.drop_height, Interval::closed(0, max_drop), "m",
        "V_p = sqrt(2 g h) at most 1000 m/s");
  check("projectile.impact_speed", p.impact_speed, Interval::closed(0, kMaxSpeed), "m/s",
        "0: from drop_height");
  if (p.drop_height == 0.0 && p.impact_speed == 0.0) {
    fail("projectile.drop_height",
         "must be > 0 m when projectile.impact_speed is 0 (the impact needs V_p > 0), got 0");
  }
  const char* axes[] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    check(std::string("projectile.spin.") + axes[i], p.spin[i],
          Interval::closed(-kMaxSpin, kMaxSpin), "rad/s");
  }
  if (p.spin.norm() > kMaxSpin) {
    fail("projectile.spin", "|spin| must be at most " + format_bound(kMaxSpin) + " rad/s, got " +
                                format_spec_number(p.spin.norm()));
  }
  // The sphere must come down inside the wall; model/impact_point_check.hpp then keeps the
  // expected crater inside it too.
  const double reach = 0.5 * (config.container.diameter - p.diameter);
  const char* note =
      "the projectile inside the container: (container.diameter - projectile.diameter) / 2";
  check("projectile.impact_point.x", p.impact_x, Interval::open(-reach, reach), "m", note);
  check("projectile.impact_point.z", p.impact_z, Interval::open(-reach, reach), "m", note);
}

void validate_outputs(const SceneConfig& config) {
  const Outputs& o = config.outputs;
  const Interval interval = Interval::left_open(0, kMaxSimulatedTime);
  check("outputs.kinematics_interval", o.kinematics_interval, interval, "s");
  check("outputs.field_interval", o.field_interval, interval, "s");
  check("outputs.acceleration_window", o.acceleration_window, interval, "s");
  check("outputs.progress_interval", o.progress_interval, interval, "s");
  const Interval cell = Interval::closed(0, config.container.diameter);
  const char* note = "0: derived from the mean grain diameter; at most container.diameter";
  check("outputs.field_cell_size", o.field_cell_size, cell, "m", note);
  check("outputs.height_map_cell_size", o.height_map_cell_size, cell, "m", note);
  // Each particle frame holds every grain and stays in memory until the result is written.
  constexpr double kMaxParticleFrames = 1000;
  if (o.frame_interval != 0.0) {
    check("outputs.frame_interval", o.frame_interval,
          Interval::closed(config.stop.max_time / kMaxParticleFrames, config.stop.max_time), "s",
          "0: off; at most 1000 frames over stop.max_time");
  }
}

void validate_stop(const StopCriteria& s) {
  check("stop.max_time", s.max_time, Interval::left_open(0, kMaxSimulatedTime), "s");
  check("stop.rest_speed", s.rest_speed, Interval::closed(0, kMaxSpeed), "m/s", "0: 1 % of V_p");
  check("stop.rest_duration", s.rest_duration, Interval::left_open(0, s.max_time), "s",
        "at most stop.max_time");
  check("stop.bed_energy_ratio", s.bed_energy_ratio, Interval::left_open(0, 1), "");
}

// Each parameter the forms read, in its registered range (contact/sub_model_registry.hpp),
// whichever form runs: a value the spec states is checked even where it is not read.
void validate_contact_law(const ContactSubModels& c) {
  for (const ContactLawParameter* parameter : contact_law_parameters()) {
    check("contact_law." + std::string(parameter->field), c.*parameter->value, parameter->range, "",
          parameter_note(*parameter));
  }
}

void validate_model(const ModelReduction& m) {
  check("model.stiffness_scale", m.stiffness_scale, Interval::left_open(0, 1), "",
        "1: the spec's moduli");
  check("model.quiescence.speed_fraction", m.quiescence.speed_fraction, Interval::left_open(0, 0.1),
        "", "of V_p");
  check("model.quiescence.quiet_steps", static_cast<double>(m.quiescence.quiet_steps),
        Interval::closed(2, 100000), "steps");
  check("model.quiescence.force_fraction", m.quiescence.force_fraction, Interval::left_open(0, 1),
        "", "of the grain's weight");
  check("model.auto_size.diameter_margin", m.auto_size.diameter_margin, Interval::closed(1.2, 10),
        "", "container diameter over the expected D_c");
  check("model.auto_size.depth_margin", m.auto_size.depth_margin, Interval::closed(0.5, 20), "",
        "projectile diameters below the expected depth");
  check("model.auto_size.repose_friction", m.auto_size.repose_friction, Interval::left_open(0, 2),
        "");
  check("model.error_bound", m.error_bound, Interval::right_open(0, 1), "", "0: none");
}

}  // namespace

std::string format_spec_number(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

void validate_scene(const SceneConfig& config) {
  validate_name(config.name);
  validate_material("materials.grain", config.grain_material);
  validate_material("materials.projectile", config.projectile.material);
  validate_material("materials.wall", config.wall_material);
  validate_coefficients("coefficients.grain_grain", config.grain_grain);
  validate_coefficients("coefficients.grain_projectile", config.grain_projectile);
  validate_coefficients("coefficients.grain_wall", config.grain_wall);
  validate_contact_law(config.contact_law);
  // Later checks use the container, the grains and gravity as bounds, so those come first.
  validate_container(config.container);
  validate_size_distribution(config);
  validate_bed(config.bed);
  validate_insertion_column(config);
  validate_fit(config);
  validate_model(config.model);
  validate_numerics(config);
  validate_projectile(config);
  validate_outputs(config);
  validate_stop(config.stop);
}

}  // namespace crater
