// Each contact sub-model on its own (the registered kernels of sub_model_registry.hpp), against
// what its form says and against rigid-body mechanics: the two Coulomb limits, and every
// rolling-resistance model.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <string>
#include <vector>

#include "crater/admission/time_step.hpp"
#include "crater/contact/contact_forms.hpp"
#include "crater/contact/contact_law.hpp"
#include "engine_test_support.hpp"

namespace crater {
namespace {

using testing::kSand;
using testing::kSteel;

ContactSubModels forms(TangentialModel t, RollingModel r = RollingModel::kEpsd2) {
  ContactSubModels f;
  f.tangential = t;
  f.rolling = r;
  return f;
}

// ---------------------------------------------------------------------------------------------
// Tangential spring and its Coulomb limit, called directly.

struct TangentialCase {
  ContactParameters p;
  Vec3 normal = Vec3::UnitY();
  double a = 0.0, damping_root = 0.0, stiffness = 0.0, damping = 0.0;
  double normal_force = 1e-3;  // N
};

TangentialCase tangential_case(TangentialModel model) {
  TangentialCase c;
  c.p = make_contact_parameters(kSand, kSteel, {0.6, 0.5, 0.0}, forms(model));
  const double r_c = 5e-4, overlap = 1e-6, m_c = 1e-6;
  c.a = std::sqrt(r_c * overlap);
  c.damping_root = std::sqrt(c.a * m_c);
  c.stiffness = 8.0 * c.p.effective_shear * c.a;
  c.damping = c.p.tangential_damping_scale * c.damping_root;
  return c;
}

// The registered kernel of the case's form.
Vec3 tangential_force(TangentialCase& c, Vec3& shear, const Vec3& v_t, double dt) {
  NormalForce fn;
  fn.magnitude = c.normal_force;
  fn.contact_length = c.a;
  fn.damping_root = c.damping_root;
  Vec3 force;
  with_form(TangentialForms{}, c.p.forms.tangential,
            [&]<typename T>() { force = T::force(shear, c.normal, v_t, fn, c.p, dt); });
  return force;
}

TEST(CoulombLimit, CappedSpringDashpotSlidesAtMuFnAndKeepsTheSpringsShare) {
  TangentialCase c = tangential_case(TangentialModel::kCappedSpringDashpot);
  const double limit = c.p.friction * c.normal_force;
  Vec3 shear(3.0 * limit / c.stiffness, 0.0, 0.0);  // the spring alone is 3× the limit
  const Vec3 v_t(0.0, 0.0, 0.01);
  const Vec3 f = tangential_force(c, shear, v_t, 0.0);
  EXPECT_NEAR(f.norm(), limit, 1e-12 * limit);
  // The whole force (spring + dashpot) is scaled; the spring keeps F − (−γ v_t).
  const Vec3 expected_shear = -(f + c.damping * v_t) / c.stiffness;
  EXPECT_LT((shear - expected_shear).norm(), 1e-12 * expected_shear.norm());
}

TEST(CoulombLimit, LiggghtsSlidesAtMuFnWithoutDashpotAndRescalesTheHistory) {
  TangentialCase c = tangential_case(TangentialModel::kLiggghtsHistory);
  const double limit = c.p.friction * c.normal_force;
  Vec3 shear(3.0 * limit / c.stiffness, 0.0, 0.0);
  const Vec3 v_t(0.0, 0.0, 0.01);
  const Vec3 f = tangential_force(c, shear, v_t, 0.0);
  EXPECT_NEAR(f.norm(), limit, 1e-12 * limit);
  // No dashpot while sliding: the force lies along the spring, which carries all of it.
  EXPECT_NEAR(f.z(), 0.0, 1e-15);
  EXPECT_LT((shear + f / c.stiffness).norm(), 1e-12 * shear.norm());
}

// Sticking, the LIGGGHTS form adds the dashpot after the test, so the total may exceed μ|F_n|;
// the capped form never does.
TEST(CoulombLimit, OnlyTheSpringIsTestedInLiggghtsForm) {
  for (const ContactForm<TangentialModel>& form : contact_forms<TangentialModel>()) {
    const TangentialModel model = form.model;
    TangentialCase c = tangential_case(model);
    const double limit = c.p.friction * c.normal_force;
    Vec3 shear(0.9 * limit / c.stiffness, 0.0, 0.0);
    const Vec3 v_t(0.3 * limit / c.damping, 0.0, 0.0);  // dashpot pushes along the spring
    const Vec3 f = tangential_force(c, shear, v_t, 0.0);
    if (model == TangentialModel::kLiggghtsHistory) {
      EXPECT_NEAR(f.norm(), 1.2 * limit, 1e-9 * limit);
    } else {
      EXPECT_NEAR(f.norm(), limit, 1e-12 * limit);
    }
  }
}

// A separating contact's damped F_n is negative: LIGGGHTS caps at μ|F_n|, LAMMPS' form at 0.
TEST(CoulombLimit, NegativeNormalForceCapsAtItsMagnitudeOnlyInLiggghtsForm) {
  for (const ContactForm<TangentialModel>& form : contact_forms<TangentialModel>()) {
    const TangentialModel model = form.model;
    TangentialCase c = tangential_case(model);
    c.normal_force = -1e-3;
    Vec3 shear(1.0, 0.0, 0.0);
    const double expected = model == TangentialModel::kLiggghtsHistory ? c.p.friction * 1e-3 : 0.0;
    EXPECT_NEAR(tangential_force(c, shear, Vec3::Zero(), 0.0).norm(), expected, 1e-15);
  }
}

// After the normal turns, LIGGGHTS projects the history (it shortens); LAMMPS' form rotates it.
TEST(TangentialHistory, LiggghtsProjectsWhereLammpsRotates) {
  for (const ContactForm<TangentialModel>& form : contact_forms<TangentialModel>()) {
    const TangentialModel model = form.model;
    TangentialCase c = tangential_case(model);
    c.normal_force = 1e3;  // far from sliding
    c.normal = Vec3(std::sin(0.1), std::cos(0.1), 0.0);
    Vec3 shear(1e-9, 0.0, 0.0);
    tangential_force(c, shear, Vec3::Zero(), 0.0);
    const double expected =
        model == TangentialModel::kLiggghtsHistory ? 1e-9 * std::cos(0.1) : 1e-9;
    EXPECT_NEAR(shear.norm(), expected, 1e-12 * expected);
    EXPECT_NEAR(shear.dot(c.normal), 0.0, 1e-24);
  }
}

// ---------------------------------------------------------------------------------------------
// Rolling resistance, the registered kernels called directly.

double rolling_stiffness(const RollingContact& c, const ContactParameters& p) {
  double k_r = 0.0;
  with_form(RollingForms{}, p.forms.rolling, [&]<typename R>() { k_r = R::stiffness(c, p); });
  return k_r;
}

Vec3 rolling_torque(Vec3& history, const Vec3& n, const Vec3& spin, const RollingContact& c,
                    const ContactParameters& p, double dt) {
  Vec3 torque;
  with_form(RollingForms{}, p.forms.rolling, [&]<typename R>() {
    torque = rolling_resistance_torque<R>(history, n, spin, c, p, dt);
  });
  return torque;
}

// The forms whose rolling history holds `what`.
std::vector<RollingModel> rolling_forms_keeping(std::initializer_list<HistoryQuantity> what) {
  std::vector<RollingModel> out;
  for (const ContactForm<RollingModel>& form : contact_forms<RollingModel>()) {
    if (std::find(what.begin(), what.end(), form.history) != what.end()) out.push_back(form.model);
  }
  return out;
}

// The EPSD forms: those whose history is the spring torque.
TEST(RollingTorque, EpsdFormsAccumulateIncrementallyAndCapAtMuRRcFn) {
  const double r_c = 5e-4, overlap = 1e-6, fn = 1e-3, dt = 1e-6;
  const std::vector<RollingModel> epsd = rolling_forms_keeping({HistoryQuantity::kTorque});
  ASSERT_FALSE(epsd.empty());
  for (RollingModel model : epsd) {
    ContactSubModels f = forms(TangentialModel::kLiggghtsHistory, model);
    f.rolling_stiffness_factor = 4.0;
    const ContactParameters p = make_contact_parameters(kSand, kSteel, {0.6, 0.5, 0.3}, f);
    const double a = std::sqrt(r_c * overlap);
    const RollingContact contact{4.0 / 3.0 * p.effective_youngs * a, a, r_c, fn, 0.0};
    const double k_r = model == RollingModel::kEpsd2 ? 8.0 * p.effective_shear * a * r_c * r_c
                       : model == RollingModel::kEpsd3
                           ? 4.0 * 0.09 * r_c * r_c * contact.normal_stiffness
                           : 2.25 * 0.09 * r_c * r_c * contact.normal_stiffness;
    EXPECT_NEAR(rolling_stiffness(contact, p), k_r, 1e-12 * k_r) << rolling_model_name(model);
    // A spin with a normal (torsion) part, which the rolling law ignores.
    const Vec3 n = Vec3::UnitY(), spin(1e-3, 5.0, 0.0);
    Vec3 history = Vec3::Zero();
    Vec3 torque;
    for (int k = 0; k < 10; ++k) torque = rolling_torque(history, n, spin, contact, p, dt);
    const Vec3 expected(-k_r * 1e-3 * 10 * dt, 0.0, 0.0);
    ASSERT_LT(expected.norm(), 0.3 * r_c * fn);  // still below mobilisation
    EXPECT_LT((torque - expected).norm(), 1e-9 * expected.norm()) << rolling_model_name(model);
    // Far beyond mobilisation the torque is μ_r r_c |F_n|.
    const Vec3 fast_spin(1.0, 5.0, 0.0);
    for (int k = 0; k < 100000; ++k) torque = rolling_torque(history, n, fast_spin, contact, p, dt);
    EXPECT_NEAR(torque.norm(), 0.3 * r_c * fn, 1e-12 * r_c * fn) << rolling_model_name(model);
  }
}

// The angle spring multiplies the whole accumulated angle by today's k_r; the EPSD forms keep
// the torque they accumulated when the contact stiffens.
TEST(RollingTorque, AngleSpringRescalesWithStiffnessWhereEpsdKeepsItsTorque) {
  const double r_c = 5e-4, fn = 1.0, dt = 1e-6;
  const Vec3 n = Vec3::UnitY(), spin(1e-3, 0.0, 0.0);
  for (RollingModel model :
       rolling_forms_keeping({HistoryQuantity::kAngle, HistoryQuantity::kTorque})) {
    const ContactParameters p = make_contact_parameters(
        kSand, kSteel, {0.6, 0.5, 0.3}, forms(TangentialModel::kLiggghtsHistory, model));
    RollingContact soft{1e3, 1e-5, r_c, fn, 0.0};
    Vec3 history = Vec3::Zero();
    const Vec3 before = rolling_torque(history, n, spin, soft, p, dt);
    RollingContact stiff = soft;
    stiff.normal_stiffness *= 2.0;
    const Vec3 after = rolling_torque(history, n, Vec3::Zero(), stiff, p, dt);
    const double ratio = after.norm() / before.norm();
    const bool angle = rolling_form(model).history == HistoryQuantity::kAngle;
    EXPECT_NEAR(ratio, angle ? 2.0 : 1.0, 1e-12) << rolling_model_name(model);
  }
}

TEST(RollingTorque, NoneAndZeroRollingFrictionGiveNoTorque) {
  const Vec3 n = Vec3::UnitY(), spin(10.0, 0.0, 0.0);
  const RollingContact c{1e3, 1e-5, 5e-4, 1.0, 0.0};
  const ContactParameters none =
      make_contact_parameters(kSand, kSteel, {0.6, 0.5, 0.3},
                              forms(TangentialModel::kLiggghtsHistory, RollingModel::kNone));
  const ContactParameters zero = make_contact_parameters(kSand, kSteel, {0.6, 0.5, 0.0});
  Vec3 h1 = Vec3::Zero(), h2 = Vec3::Zero();
  EXPECT_TRUE(rolling_torque(h1, n, spin, c, none, 1e-6).isZero(0.0));
  EXPECT_TRUE(rolling_torque(h2, n, spin, c, zero, 1e-6).isZero(0.0));
  EXPECT_TRUE(h1.isZero(0.0));
}

}  // namespace
}  // namespace crater
