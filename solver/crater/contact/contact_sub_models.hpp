// Which form of each contact sub-model a scene runs (scene.proto's ContactLaw), and the terms
// the registry (sub_model_registry.hpp) describes each form in: its parameters and what its
// history holds; what it says of each form is asked through contact_forms.hpp. The paper ran
// LIGGGHTS, so its forms are offered next to the ones crater used before, for A/B runs
// (docs/engine.md says which is the default and why; docs/model.md measures the differences).
#pragma once

#include <string_view>

#include "crater/core/interval.hpp"

namespace crater {

// Rolling resistance (LIGGGHTS-PUBLIC's rolling_model_*.h; PHYSICS.md, "Contact model").
enum class RollingModel {
  kNone,  // no rolling torque
  kAngleSpring,  // crater ≤ 0.5: T = −k_r Δθ_r on the accumulated angle, k_r = 2.25 μ_r² r_c² κ_n
  kEpsd,   // LIGGGHTS epsd: incremental torque, k_r = 2.25 μ_r² r_c² κ_n, optional dashpot
  kEpsd2,  // LIGGGHTS epsd2: incremental torque, k_r = κ_t r_c², no dashpot
  kEpsd3,  // LIGGGHTS epsd3: incremental torque, k_r = k_s μ_r² r_c² κ_n, optional dashpot
};

// Tangential spring with its Coulomb limit.
enum class TangentialModel {
  // LAMMPS' form (crater ≤ 0.5): spring + dashpot capped together at μ max(F_n, 0); history
  // rotated into the tangent plane keeping its length; lever arm r.
  kCappedSpringDashpot,
  // LIGGGHTS' tangential_model_history.h: the spring alone is tested against μ|F_n|; on slip
  // the history is rescaled and no dashpot acts; history projected (not rescaled) onto the
  // tangent plane after the increment; lever arm r − δ_n/2 (surface_model_default.h).
  kLiggghtsHistory,
};

// The scene's choice: one form per sub-model and the parameters the forms read (each declared,
// with its range, by the forms that read it in sub_model_registry.hpp). The defaults are the
// first form of each list there.
struct ContactSubModels {
  RollingModel rolling = RollingModel::kEpsd2;
  TangentialModel tangential = TangentialModel::kLiggghtsHistory;
  // epsd3's coeffRollStiffness k_s: k_r = k_s μ_r² r_c² κ_n, i.e. the mobilisation angle of the
  // paper's k_r = μ_r r_c F_n / θ_r^m is θ_r^m = δ_n / (k_s μ_r r_c).
  double rolling_stiffness_factor = 2.25;
  // epsd/epsd3's coeffRollVisc η_r: a dashpot 2 η_r √(I_r k_r) on the relative rolling rate
  // while the spring is not fully mobilised. 0: none (the paper omits rolling damping).
  double rolling_viscous_damping = 0.0;

  bool operator==(const ContactSubModels&) const = default;
};

// A parameter of one or more forms: its field in scene.proto's ContactLaw (a double), where
// ContactSubModels keeps it, the values allowed and its symbol in the docs and messages.
struct ContactLawParameter {
  std::string_view field;
  double ContactSubModels::*value;
  Interval range;
  std::string_view symbol;
};

// What a form keeps in its slot of the contact's history (ContactHistory: shear for the
// tangential forms, rolling for the rolling ones).
enum class HistoryQuantity { kNone, kDisplacement, kAngle, kTorque };

// The doubles of a history slot a form uses (LAMMPS' size_history): a vector, or nothing.
constexpr int history_size(HistoryQuantity q) { return q == HistoryQuantity::kNone ? 0 : 3; }

}  // namespace crater
