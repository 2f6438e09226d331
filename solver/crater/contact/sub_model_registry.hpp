// The forms of the contact sub-models, each registered once: its name in the spec, the
// parameters it reads with their allowed ranges, what its history slot keeps, and its kernel
// (the arithmetic lives in mindlin_tangential.hpp and rolling_resistance.hpp; a form picks its
// pieces). As LAMMPS' GRANULAR package has each sub-model declare its name, coefficients and
// history size once, everything else follows the two lists at the end: the spec's names and
// their messages (contact_forms.cpp), the parameters' reading and ranges
// (spec/spec_adapter.cpp, scene_validation.cpp), the docs' tables (checked by
// tests/test_engine_contact_registry.cpp) and the force loops, which are instantiated per
// combination of forms, as HOOMD templates its loops on the evaluator, and pick it once per call
// (with_contact_forms) rather than per contact.
#pragma once

#include <array>
#include <stdexcept>
#include <string_view>

#include "crater/contact/contact_parameters.hpp"
#include "crater/contact/contact_sub_models.hpp"
#include "crater/contact/hertz_normal.hpp"
#include "crater/contact/mindlin_tangential.hpp"
#include "crater/contact/rolling_resistance.hpp"
#include "crater/core/vec3.hpp"

namespace crater {

// ---------------------------------------------------------------------------------------------
// Parameters (fields of scene.proto's ContactLaw), each read by the forms that list it.

inline constexpr ContactLawParameter kRollingStiffnessFactor{
    "rolling_stiffness_factor", &ContactSubModels::rolling_stiffness_factor,
    Interval::left_open(0, 100), "k_s"};
inline constexpr ContactLawParameter kRollingViscousDamping{
    "rolling_viscous_damping", &ContactSubModels::rolling_viscous_damping, Interval::closed(0, 10),
    "eta_r"};

// All of them, in the spec's order (scene.proto's field numbers).
inline constexpr std::array<const ContactLawParameter*, 2> kContactLawParameters{
    &kRollingStiffnessFactor, &kRollingViscousDamping};

template <std::size_t N>
using ParameterList = std::array<const ContactLawParameter*, N>;

// ---------------------------------------------------------------------------------------------
// Tangential forms: force(shear history, n, v_t, the normal law's output, p, dt) → F_t on i, and
// where the force acts (the lever arms).

// LIGGGHTS' tangential_model_history.h, with the contact point mid-overlap of
// surface_model_default.h (lever arms r − δ_n/2).
struct LiggghtsTangential {
  static constexpr TangentialModel kModel = TangentialModel::kLiggghtsHistory;
  static constexpr std::string_view kName = "liggghts";
  static constexpr HistoryQuantity kHistory = HistoryQuantity::kDisplacement;  // δ_t
  static constexpr ParameterList<0> kParameters{};
  static constexpr bool kMidOverlapLevers = true;
  [[gnu::always_inline]] static Vec3 force(Vec3& shear, const Vec3& normal,
                                           const Vec3& tangential_velocity, const NormalForce& fn,
                                           const ContactParameters& p, double dt) {
    return liggghts_tangential_force(shear, normal, tangential_velocity, fn.contact_length,
                                     fn.damping_root, fn.magnitude, p, dt);
  }
};

// LAMMPS' capped spring + dashpot (crater ≤ 0.5), lever arms r.
struct CappedSpringDashpotTangential {
  static constexpr TangentialModel kModel = TangentialModel::kCappedSpringDashpot;
  static constexpr std::string_view kName = "lammps";
  static constexpr HistoryQuantity kHistory = HistoryQuantity::kDisplacement;  // δ_t
  static constexpr ParameterList<0> kParameters{};
  static constexpr bool kMidOverlapLevers = false;
  [[gnu::always_inline]] static Vec3 force(Vec3& shear, const Vec3& normal,
                                           const Vec3& tangential_velocity, const NormalForce& fn,
                                           const ContactParameters& p, double dt) {
    return mindlin_tangential_force(shear, normal, tangential_velocity, fn.contact_length,
                                    fn.damping_root, fn.magnitude, p, dt);
  }
};

// ---------------------------------------------------------------------------------------------
// Rolling forms: stiffness(contact, p) → k_r, torque(rolling history, n, ω_i − ω_j, contact, p,
// dt) → T_r on i; kDashpot: the form has the EPSD dashpot, so the loops compute I_r when
// η_r > 0 (contact_geometry.hpp); kWallSpinAsLiggghts: against a wall the form sees LIGGGHTS'
// scaled spin (rolling_relative_spin, contact_law.hpp).

// LIGGGHTS' EPSD family (rolling_model_epsd*.h): one incremental spring torque, capped, with the
// dashpot where the form has one; each form brings its own k_r (stiffness) and kDashpot.
template <typename Form>
struct EpsdFamily {
  static constexpr HistoryQuantity kHistory = HistoryQuantity::kTorque;
  static constexpr bool kWallSpinAsLiggghts = true;
  [[gnu::always_inline]] static Vec3 torque(Vec3& history, const Vec3& normal,
                                            const Vec3& relative_spin, const RollingContact& c,
                                            const ContactParameters& p, double dt) {
    return epsd_rolling_torque(history, normal, relative_spin, c, p, Form::stiffness(c, p),
                               Form::kDashpot, dt);
  }
};

// LIGGGHTS' rolling_model_epsd2.h: k_r = κ_t r_c², no dashpot (the default: docs/engine.md).
struct Epsd2Rolling : EpsdFamily<Epsd2Rolling> {
  static constexpr RollingModel kModel = RollingModel::kEpsd2;
  static constexpr std::string_view kName = "epsd2";
  static constexpr ParameterList<0> kParameters{};
  static constexpr bool kDashpot = false;
  static double stiffness(const RollingContact& c, const ContactParameters& p) {
    return epsd2_rolling_stiffness(c, p);
  }
};

// LIGGGHTS' rolling_model_epsd.h: k_r = 2.25 μ_r² r_c² κ_n, dashpot η_r.
struct EpsdRolling : EpsdFamily<EpsdRolling> {
  static constexpr RollingModel kModel = RollingModel::kEpsd;
  static constexpr std::string_view kName = "epsd";
  static constexpr ParameterList<1> kParameters{&kRollingViscousDamping};
  static constexpr bool kDashpot = true;
  static double stiffness(const RollingContact& c, const ContactParameters& p) {
    return epsd_rolling_stiffness(c, p);
  }
};

// LIGGGHTS' rolling_model_epsd3.h: k_r = k_s μ_r² r_c² κ_n, dashpot η_r.
struct Epsd3Rolling : EpsdFamily<Epsd3Rolling> {
  static constexpr RollingModel kModel = RollingModel::kEpsd3;
  static constexpr std::string_view kName = "epsd3";
  static constexpr ParameterList<2> kParameters{&kRollingStiffnessFactor, &kRollingViscousDamping};
  static constexpr bool kDashpot = true;
  static double stiffness(const RollingContact& c, const ContactParameters& p) {
    return epsd3_rolling_stiffness(c, p);
  }
};

// crater ≤ 0.5: T = −k_r Δθ_r on the accumulated angle, epsd's k_r, no dashpot.
struct AngleSpringRolling {
  static constexpr RollingModel kModel = RollingModel::kAngleSpring;
  static constexpr std::string_view kName = "angle_spring";
  static constexpr HistoryQuantity kHistory = HistoryQuantity::kAngle;  // Δθ_r
  static constexpr ParameterList<0> kParameters{};
  static constexpr bool kDashpot = false;
  static constexpr bool kWallSpinAsLiggghts = false;
  static double stiffness(const RollingContact& c, const ContactParameters& p) {
    return epsd_rolling_stiffness(c, p);
  }
  [[gnu::always_inline]] static Vec3 torque(Vec3& history, const Vec3& normal,
                                            const Vec3& relative_spin, const RollingContact& c,
                                            const ContactParameters& p, double dt) {
    return angle_spring_rolling_torque(history, normal, relative_spin, c, p, stiffness(c, p), dt);
  }
};

// No rolling torque; the rolling history is neither read nor written.
struct NoRolling {
  static constexpr RollingModel kModel = RollingModel::kNone;
  static constexpr std::string_view kName = "none";
  static constexpr HistoryQuantity kHistory = HistoryQuantity::kNone;
  static constexpr ParameterList<0> kParameters{};
  static constexpr bool kDashpot = false;
  static constexpr bool kWallSpinAsLiggghts = false;
  static double stiffness(const RollingContact&, const ContactParameters&) { return 0.0; }
  static Vec3 torque(Vec3&, const Vec3&, const Vec3&, const RollingContact&,
                     const ContactParameters&, double) {
    return Vec3::Zero();
  }
};

// ---------------------------------------------------------------------------------------------
// The registry: the forms of each sub-model, the default first (ContactSubModels' initialiser).
// Adding a form: its arithmetic in a header above, its struct here and in this list, its value
// in the enum of contact_sub_models.hpp and its row in docs/engine.md's table; a new parameter
// also takes a field in scene.proto's ContactLaw and in ContactSubModels.

template <typename... Forms>
struct FormList {};

using TangentialForms = FormList<LiggghtsTangential, CappedSpringDashpotTangential>;
using RollingForms =
    FormList<Epsd2Rolling, EpsdRolling, Epsd3Rolling, AngleSpringRolling, NoRolling>;

template <typename First, typename... Rest>
constexpr auto first_model(FormList<First, Rest...>) {
  return First::kModel;
}
static_assert(first_model(TangentialForms{}) == ContactSubModels{}.tangential,
              "the default tangential form is listed first");
static_assert(first_model(RollingForms{}) == ContactSubModels{}.rolling,
              "the default rolling form is listed first");

// One combination of forms: what a force loop is instantiated for.
template <typename T, typename R>
struct ContactForms {
  using Tangential = T;
  using Rolling = R;
};

// visit.template operator()<F>() for every form F of the list, in order.
template <typename... Forms, typename Visit>
void for_each_form(FormList<Forms...>, Visit&& visit) {
  (visit.template operator()<Forms>(), ...);
}

// visit.template operator()<F>() for the form F of the list registered as `model`.
template <typename... Forms, typename Model, typename Visit>
void with_form(FormList<Forms...>, Model model, Visit&& visit) {
  const bool found =
      ((model == Forms::kModel && (visit.template operator()<Forms>(), true)) || ...);
  if (!found) throw std::logic_error("a contact sub-model form missing from the registry");
}

// The one dispatch of a force loop: visit.template operator()<ContactForms<T, R>>() for the
// forms the scene runs.
template <typename Visit>
void with_contact_forms(const ContactSubModels& forms, Visit&& visit) {
  with_form(TangentialForms{}, forms.tangential, [&]<typename T>() {
    with_form(RollingForms{}, forms.rolling,
              [&]<typename R>() { visit.template operator()<ContactForms<T, R>>(); });
  });
}

}  // namespace crater
