// Every rolling-resistance model in a simulation: a sphere on a flat wall. Fully mobilised, the
// rolling torque μ_r r F_n decelerates a sphere rolling without slip at (5/7) μ_r g (m a r =
// −F_t r, I a / r = F_t r − μ_r r m g, I = (2/5) m r²); below mobilisation the spring k_r
// rocks a frictionless sphere at ω_r = √(k_r / I), damped by the EPSD dashpot at
// ζ = η_r √(I_r / I) = η_r √3.5 (I_r = 1.4 m r² on a wall).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "crater/admission/time_step.hpp"
#include "crater/contact/contact_forms.hpp"
#include "crater/contact/contact_law.hpp"
#include "crater/contact/sub_model_registry.hpp"
#include "crater/state/container_walls.hpp"
#include "engine_test_support.hpp"

namespace crater {
namespace {

using testing::kSand;
using testing::kSteel;

constexpr double kRadius = 5e-4, kG = 9.81, kMuR = 0.3;

// The registered forms with a rolling spring (a history), and those that read η_r (a dashpot).
std::vector<RollingModel> spring_models() {
  std::vector<RollingModel> out;
  for (const ContactForm<RollingModel>& form : contact_forms<RollingModel>()) {
    if (form.history != HistoryQuantity::kNone) out.push_back(form.model);
  }
  return out;
}

std::vector<RollingModel> dashpot_models() {
  std::vector<RollingModel> out;
  for (const ContactForm<RollingModel>& form : contact_forms<RollingModel>()) {
    for (const ContactLawParameter* q : form.parameters) {
      if (q == &kRollingViscousDamping) out.push_back(form.model);
    }
  }
  return out;
}

ContactSubModels rolling(RollingModel model, double damping = 0.0) {
  ContactSubModels f;
  f.rolling = model;
  f.rolling_stiffness_factor = 5.0;  // epsd3: a k_s other than epsd's 2.25
  f.rolling_viscous_damping = damping;
  return f;
}

// A sphere resting on the bottom at its static Hertz overlap, so the normal force is its weight.
Simulation resting_sphere(const ContactSubModels& forms, double friction, double dt_fraction) {
  const ContactModel model = testing::uniform_model(kSand, kSteel, {0.6, friction, kMuR}, forms);
  Particles g;
  g.add(0, Vec3::Zero(), kRadius, kSand.density);
  const double weight = g.mass[0] * kG;
  const double overlap = std::pow(
      weight / (4.0 / 3.0 * model.grain_wall.effective_youngs * std::sqrt(kRadius)), 2.0 / 3.0);
  g.position[0] = Vec3(0, kRadius - overlap, 0);
  const double dt = dt_fraction * rayleigh_time(kRadius, kSand);
  return Simulation(g, ContainerWalls{0.0, 10.0, std::nullopt}, model, testing::settings(dt, kG));
}

double static_overlap(const Simulation& s) { return kRadius - s.grains().position[0].y(); }

TEST(RollingModels, FullyMobilisedRollingDeceleratesAtFiveSeventhsMuRG) {
  for (RollingModel m : spring_models()) {
    Simulation sim = resting_sphere(rolling(m), 0.5, 0.1);
    const double v0 = 0.05;
    sim.grains().velocity[0] = Vec3(v0, 0, 0);
    sim.grains().angular_velocity[0] = Vec3(0, 0, -v0 / kRadius);  // rolling without slip
    const double deceleration = 5.0 / 7.0 * kMuR * kG, stop_time = v0 / deceleration;
    sim.run(static_cast<std::int64_t>(0.2 * stop_time / sim.time_step()));
    const double t1 = sim.time(), v1 = sim.grains().velocity[0].x();
    sim.run(static_cast<std::int64_t>(0.6 * stop_time / sim.time_step()));
    const double t2 = sim.time(), v2 = sim.grains().velocity[0].x();
    EXPECT_NEAR((v1 - v2) / (t2 - t1), deceleration, 0.01 * deceleration) << rolling_model_name(m);
  }
}

TEST(RollingModels, WithoutRollingResistanceTheSphereRollsOn) {
  Simulation sim = resting_sphere(rolling(RollingModel::kNone), 0.5, 0.1);
  sim.grains().velocity[0] = Vec3(0.05, 0, 0);
  sim.grains().angular_velocity[0] = Vec3(0, 0, -0.05 / kRadius);
  sim.run(static_cast<std::int64_t>(0.02 / sim.time_step()));
  EXPECT_NEAR(sim.grains().velocity[0].x(), 0.05, 1e-4 * 0.05);
}

// k_r of each model at the sphere's static contact with the wall (r_c = r).
double expected_rolling_stiffness(RollingModel m, const Simulation& sim) {
  const ContactParameters& p = sim.model().grain_wall;
  const double a = std::sqrt(kRadius * static_overlap(sim));
  const double kappa_n = 4.0 / 3.0 * p.effective_youngs * a, kappa_t = 8.0 * p.effective_shear * a;
  const double mu_r_r = kMuR * kRadius;
  switch (m) {  // no default: a new form is refused by -Wswitch until its k_r is written here
    case RollingModel::kEpsd2:
      return kappa_t * kRadius * kRadius;
    case RollingModel::kEpsd3:
      return 5.0 * mu_r_r * mu_r_r * kappa_n;
    case RollingModel::kEpsd:
    case RollingModel::kAngleSpring:
      return 2.25 * mu_r_r * mu_r_r * kappa_n;
    case RollingModel::kNone:
      break;
  }
  return 0.0;
}

// Times at which ω_z changes sign, and |ω_z| at each extremum between them.
struct Rocking {
  std::vector<double> crossings;
  std::vector<double> peaks;
};

Rocking rock(Simulation& sim, double spin, double duration) {
  sim.grains().angular_velocity[0] = Vec3(0, 0, spin);
  Rocking r;
  double previous = spin, peak = std::abs(spin);
  while (sim.time() < duration) {
    sim.step();
    const double w = sim.grains().angular_velocity[0].z();
    peak = std::max(peak, std::abs(w));
    if ((w > 0) != (previous > 0)) {
      r.crossings.push_back(sim.time());
      r.peaks.push_back(peak);
      peak = 0.0;
    }
    previous = w;
  }
  return r;
}

TEST(RollingModels, BelowMobilisationTheSpringRocksAtItsFrequency) {
  for (RollingModel m : spring_models()) {
    Simulation sim = resting_sphere(rolling(m), 0.0, 0.02);  // frictionless: rotation alone
    const double k_r = expected_rolling_stiffness(m, sim);
    const double inertia = 0.4 * sim.grains().mass[0] * kRadius * kRadius;
    const double omega_r = std::sqrt(k_r / inertia), period = 2 * M_PI / omega_r;
    // Amplitude a fifth of the mobilisation angle μ_r r m g / k_r.
    const double spin = 0.2 * omega_r * kMuR * kRadius * sim.grains().mass[0] * kG / k_r;
    const Rocking r = rock(sim, spin, 6.2 * period);
    ASSERT_GE(r.crossings.size(), 10u) << rolling_model_name(m);
    const double measured = 2.0 * (r.crossings.back() - r.crossings.front()) /
                            static_cast<double>(r.crossings.size() - 1);
    EXPECT_NEAR(measured, period, 0.01 * period) << rolling_model_name(m);
    EXPECT_NEAR(r.peaks.back(), spin, 0.01 * spin) << "undamped " << rolling_model_name(m);
  }
}

TEST(RollingModels, EpsdDashpotDampsTheRockingAtItsDampingRatio) {
  const double eta = 0.05, zeta = eta * std::sqrt(3.5);
  ASSERT_FALSE(dashpot_models().empty());
  for (RollingModel m : dashpot_models()) {
    Simulation sim = resting_sphere(rolling(m, eta), 0.0, 0.02);
    const double k_r = expected_rolling_stiffness(m, sim);
    const double omega_r = std::sqrt(k_r / (0.4 * sim.grains().mass[0] * kRadius * kRadius));
    const double spin = 0.2 * omega_r * kMuR * kRadius * sim.grains().mass[0] * kG / k_r;
    const Rocking r = rock(sim, spin, 4.2 * 2 * M_PI / omega_r);
    ASSERT_GE(r.peaks.size(), 6u);
    // Successive extrema of ω are half a period apart: ratio exp(−π ζ / √(1 − ζ²)).
    const double expected = std::exp(-M_PI * zeta / std::sqrt(1 - zeta * zeta));
    const double measured = std::pow(r.peaks[5] / r.peaks[1], 1.0 / 4.0);
    EXPECT_NEAR(measured, expected, 0.01) << rolling_model_name(m);
  }
}

// The spin a form's rolling spring sees against a wall, relative to the pairs' ω_i − ω_j:
// LIGGGHTS' forms read its surface model's ω (r − δ_n/2)/(r − δ_n) (rolling_relative_spin).
double expected_wall_spin_scale(RollingModel m, double overlap) {
  switch (m) {
    case RollingModel::kEpsd:
    case RollingModel::kEpsd2:
    case RollingModel::kEpsd3:
      return (kRadius - 0.5 * overlap) / (kRadius - overlap);
    case RollingModel::kAngleSpring:
    case RollingModel::kNone:
      break;
  }
  return 1.0;
}

// One step from a zero history at δ_n = r/10 (LIGGGHTS' scale 19/18), frictionless so that the
// torque is the rolling spring's first increment k_r ω dt, once as a wall's contact and once as a
// sphere's with the same geometry (the reference: ω_i − ω_j).
TEST(RollingModels, AgainstAWallLiggghtsFormsSeeTheirSurfaceModelsScaledSpin) {
  const double overlap = 0.1 * kRadius, mass = 1e-6, dt = 1e-9;
  for (RollingModel m : spring_models()) {
    const ContactParameters p =
        testing::uniform_model(kSand, kSteel, {0.6, 0.0, kMuR}, rolling(m)).grain_wall;
    const ContactGeometry g = ContainerWalls::wall_geometry(Vec3::UnitY(), overlap, kRadius, mass);
    const BodyMotion grain{Vec3::Zero(), Vec3(0, 0, 1.0)}, wall{Vec3::Zero(), Vec3::Zero()};
    ContactHistory as_wall, as_sphere;
    Vec3 wall_torque, sphere_torque;
    with_contact_forms(p.forms, [&]<typename Forms>() {
      wall_torque =
          evaluate_contact<Forms, Partner::kWall>(g, grain, wall, p, as_wall, dt).torque_on_i;
      sphere_torque =
          evaluate_contact<Forms, Partner::kSphere>(g, grain, wall, p, as_sphere, dt).torque_on_i;
    });
    ASSERT_NE(sphere_torque.z(), 0.0) << rolling_model_name(m);
    EXPECT_NEAR(wall_torque.z() / sphere_torque.z(), expected_wall_spin_scale(m, overlap), 1e-12)
        << rolling_model_name(m);
  }
}

}  // namespace
}  // namespace crater
