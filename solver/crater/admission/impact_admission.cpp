#include "crater/admission/impact_admission.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "crater/admission/scene_validation.hpp"
#include "crater/admission/time_step.hpp"
#include "crater/contact/hertz_estimates.hpp"

namespace crater {
namespace {

constexpr double kLowestSpeed = 1e-3;     // m/s, choose_time_step's own floor
constexpr double kHighestModulus = 1e13;  // Pa, validate_scene's upper bound
constexpr int kBisections = 60;

double smallest_grain_radius(const SceneConfig& s) {
  return 0.5 * size_range(s.size_distribution).d_min;
}

// The larger peak overlap of the two collisions a grain sees at V_p (struck by the projectile,
// striking a neighbour), over its radius: the quantity the engine's blow-up check bounds.
double peak_overlap_ratio(const SceneConfig& s, double speed) {
  const double r = smallest_grain_radius(s);
  const double m = sphere_mass(r, s.grain_material.density);
  const double rp = 0.5 * s.projectile.diameter;
  const double mp = sphere_mass(rp, s.projectile.material.density);
  const auto gg = make_contact_parameters(s.grain_material, s.grain_material, s.grain_grain);
  const auto gp =
      make_contact_parameters(s.grain_material, s.projectile.material, s.grain_projectile);
  const double grains = hertz_peak_overlap(hertz_contact(r, m, r, m, gg), speed);
  const double projectile = hertz_peak_overlap(hertz_contact(r, m, rp, mp, gp), speed);
  return std::max(grains, projectile) / r;
}

// Bisection in log space for the edge between ok(lo) and !ok(hi); returns the ok side.
template <typename Ok>
double feasible_edge(double lo, double hi, const Ok& ok) {
  for (int i = 0; i < kBisections; ++i) {
    const double mid = std::sqrt(lo * hi);
    (ok(mid) ? lo : hi) = mid;
  }
  return lo;
}

// The largest V_p this scene takes (0 when none above 1 mm/s does).
double largest_speed(const SceneConfig& s, double refused_speed) {
  if (!impact_feasibility(s, kLowestSpeed).ok()) return 0.0;
  return feasible_edge(kLowestSpeed, refused_speed,
                       [&](double v) { return impact_feasibility(s, v).ok(); });
}

SceneConfig with_grain_modulus(SceneConfig s, double modulus) {
  s.grain_material.youngs_modulus = modulus;
  return s;
}

// The smallest grain modulus (as the run uses it) that takes this V_p (0 when none does).
double smallest_modulus(const SceneConfig& s, double speed) {
  const auto ok = [&](double e) {
    return impact_feasibility(with_grain_modulus(s, e), speed).ok();
  };
  if (!ok(kHighestModulus)) return 0.0;
  // feasible_edge keeps its first argument's side: bisect on 1/E so that side is the stiff one.
  return 1.0 / feasible_edge(1.0 / kHighestModulus, 1.0 / s.grain_material.youngs_modulus,
                             [&](double inverse) { return ok(1.0 / inverse); });
}

std::string number(double value) {
  std::ostringstream text;
  text.precision(3);
  text << value;
  return text.str();
}

std::string why_refused(const SceneConfig& s, const ImpactFeasibility& f) {
  if (!f.overlap_ok) {
    return "a grain struck at the impact speed would overlap its partner by " +
           number(f.overlap_ratio) +
           " of its radius (Hertz peak overlap; limit numerics.max_overlap_fraction " +
           format_spec_number(s.numerics.max_overlap_fraction) + ")";
  }
  return "the time step cannot resolve a collision at the impact speed (" + f.time_step_problem +
         ")";
}

}  // namespace

ImpactFeasibility impact_feasibility(const SceneConfig& scene, double speed) {
  ImpactFeasibility f;
  f.overlap_ratio = peak_overlap_ratio(scene, speed);
  f.overlap_ok = f.overlap_ratio <= scene.numerics.max_overlap_fraction;
  try {
    choose_time_step(scene, speed);
  } catch (const UnstableTimeStep& e) {
    f.time_step_ok = false;
    f.time_step_problem = e.what();
  }
  return f;
}

void validate_impact(const SceneConfig& scene, double stiffness_scale) {
  const double speed = impact_speed_of(scene);
  const ImpactFeasibility f = impact_feasibility(scene, speed);
  if (f.ok()) return;
  // An explicit time step is the user's choice to revisit; choose_time_step names it.
  if (!f.time_step_ok && scene.numerics.time_step > 0.0 && f.overlap_ok) {
    throw SpecError("numerics.time_step", f.time_step_problem);
  }
  const double v_max = largest_speed(scene, speed);
  const double e_min = smallest_modulus(scene, speed) / stiffness_scale;
  const std::string modulus_hint =
      e_min > 0.0 ? "materials.grain.youngs_modulus at least " + number(e_min) + " Pa at this speed"
                  : "no grain modulus up to 1e13 Pa takes this speed";
  const std::string speed_hint = v_max > 0.0 ? "at most " + number(v_max) + " m/s with these grains"
                                             : "no impact speed above 1 mm/s with these grains";
  const bool from_drop = scene.projectile.impact_speed <= 0.0;
  const Material sand = SceneConfig{}.grain_material;
  const bool blame_modulus =
      scene.grain_material.youngs_modulus / stiffness_scale < sand.youngs_modulus &&
      impact_feasibility(with_grain_modulus(scene, sand.youngs_modulus * stiffness_scale), speed)
          .ok();
  std::string field, text;
  if (blame_modulus) {
    field = "materials.grain.youngs_modulus";
    text = format_spec_number(scene.grain_material.youngs_modulus / stiffness_scale) +
           " Pa is too soft for an impact at " + number(speed) + " m/s: " + why_refused(scene, f) +
           "; use " + modulus_hint + " (or V_p " + speed_hint + ")";
  } else if (from_drop) {
    field = "projectile.drop_height";
    const double h_max = v_max * v_max / (2.0 * scene.numerics.gravity);
    text = format_spec_number(scene.projectile.drop_height) + " m (V_p = " + number(speed) +
           " m/s) is more than this scene supports: " + why_refused(scene, f) + "; use " +
           (v_max > 0.0 ? "at most " + number(h_max) + " m (V_p " + speed_hint + ")" : speed_hint) +
           ", or " + modulus_hint;
  } else {
    field = "projectile.impact_speed";
    text = format_spec_number(speed) +
           " m/s is more than this scene supports: " + why_refused(scene, f) + "; use " +
           speed_hint + ", or " + modulus_hint;
  }
  throw SpecError(field, field + ": " + text);
}

}  // namespace crater
