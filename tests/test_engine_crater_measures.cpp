// The measurement definitions of the validation report (issue 26) on synthetic data whose answer
// is known by construction: the crater's size from an azimuthal profile (the first D_c, D_0 and the
// bounded and far-field rules), the surface height map, φ near the surface, and t_c's censoring
// and a_y,peak's window from a projectile record.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "crater/diagnostics/crater_size.hpp"
#include "crater/diagnostics/height_map.hpp"
#include "crater/diagnostics/projectile_probe.hpp"
#include "crater/diagnostics/solid_fraction.hpp"

namespace crater {
namespace {

constexpr double kMm = 1e-3;

// Rings 1 mm wide out to 50 mm. Inside: a linear dip crossing zero at r_0 = 10.3 mm; then a rim
// that is an exact parabola with its crest at 13.7 mm (so the three-ring refinement is exact),
// flat zero beyond it, and a spike at 30.5 mm higher than the rim (noise, ejecta or the wall),
// all lowered by `sink`.
CraterProfile synthetic_profile(double sink) {
  CraterProfile p;
  for (int k = 0; k < 50; ++k) {
    const double r = (k + 0.5) * kMm;
    double h = 0.0;
    if (r <= 11 * kMm) {
      h = 0.5 * (r - 10.3 * kMm);
    } else {
      const double d = (r - 13.7 * kMm) / kMm;
      h = std::max(0.0, 1.0 - 0.05 * d * d) * kMm;
    }
    if (k == 30) h = 2.0 * kMm;
    p.radius.push_back(r);
    p.height_change.push_back(h - sink);
  }
  return p;
}

constexpr double kContainerRadius =
    52 * kMm;                                 // rim bound 0.8 R = 41.6 mm, reference band 36.4-46.8
constexpr double kZeroDiameter = 20.6 * kMm;  // 2 r_0
constexpr double kRimDiameter = 27.4 * kMm;   // twice the parabola's crest

TEST(CraterSize, BoundedRimSearchIgnoresASpikeFarOutside) {
  ImpactObservables o;
  const CraterProfile p = synthetic_profile(0.0);
  crater_diameters(p, 50 * kMm, o);
  bounded_crater_diameters(p, kContainerRadius, o);
  EXPECT_NEAR(o.crater_diameter_zero, kZeroDiameter, 1e-12);
  // The first definition searches out to the map's edge and takes the spike: why the bound.
  EXPECT_NEAR(o.crater_diameter, 61 * kMm, 1e-12);
  EXPECT_NEAR(o.crater_diameter_bounded, kRimDiameter, 1e-12);
  EXPECT_NEAR(o.surface_settlement, 0.0, 1e-15);
  EXPECT_NEAR(o.crater_diameter_zero_far_field, kZeroDiameter, 1e-12);
  EXPECT_NEAR(o.crater_diameter_far_field, kRimDiameter, 1e-12);
}

TEST(CraterSize, ASunkenSurfaceStillShowsItsCraterAgainstTheFarField) {
  ImpactObservables o;
  const CraterProfile p = synthetic_profile(2.7 * kMm);  // rim and spike below the initial surface
  crater_diameters(p, 50 * kMm, o);
  bounded_crater_diameters(p, kContainerRadius, o);
  EXPECT_EQ(o.crater_diameter_zero, 0.0);  // "no crater found" against the initial surface
  EXPECT_EQ(o.crater_diameter, 0.0);
  EXPECT_EQ(o.crater_diameter_bounded, 0.0);
  EXPECT_NEAR(o.surface_settlement, -2.7 * kMm, 1e-15);
  EXPECT_NEAR(o.crater_diameter_zero_far_field, kZeroDiameter, 1e-12);
  EXPECT_NEAR(o.crater_diameter_far_field, kRimDiameter, 1e-12);
}

TEST(CraterSize, ACraterFillingTheContainerHasNoBoundedRim) {
  ImpactObservables o;
  const CraterProfile p = synthetic_profile(0.0);
  crater_diameters(p, 50 * kMm, o);
  bounded_crater_diameters(p, 12 * kMm, o);  // r_0 = 10.3 mm > 0.8 R = 9.6 mm
  EXPECT_NEAR(o.crater_diameter_zero, kZeroDiameter, 1e-12);
  EXPECT_EQ(o.crater_diameter_bounded, 0.0);
}

TEST(CraterSize, ASurfaceThatNeverDipsHasNoCrater) {
  CraterProfile p;
  for (int k = 0; k < 20; ++k) {
    p.radius.push_back((k + 0.5) * kMm);
    p.height_change.push_back(0.1 * kMm);
  }
  ImpactObservables o;
  crater_diameters(p, 20 * kMm, o);
  bounded_crater_diameters(p, 25 * kMm, o);
  EXPECT_EQ(o.crater_diameter_zero, 0.0);
  EXPECT_EQ(o.crater_diameter_bounded, 0.0);
  EXPECT_EQ(o.crater_diameter_far_field, 0.0);
  EXPECT_NEAR(o.surface_settlement, 0.1 * kMm, 1e-15);
}

TEST(SurfaceHeightMap, TopOfTheHighestGrainPerColumnAndNaNElsewhere) {
  Particles g;
  g.add(0, Vec3(1 * kMm, -5 * kMm, 1 * kMm), 1 * kMm, 2600);
  g.add(1, Vec3(1.5 * kMm, -3 * kMm, 1.5 * kMm), 0.5 * kMm, 2600);  // same column, higher
  g.add(2, Vec3(-9.5 * kMm, 0, -9.5 * kMm), 0.5 * kMm, 2600);       // column outside the radius
  const Grid2D grid = column_grid(10 * kMm, 2 * kMm);
  ASSERT_EQ(grid.nx, 10);
  const std::vector<double> top = surface_height_map(g, grid, 10 * kMm);
  int defined = 0;
  for (double t : top) defined += std::isnan(t) ? 0 : 1;
  EXPECT_EQ(defined, 1);
  EXPECT_DOUBLE_EQ(top[5 * 10 + 5], -2.5 * kMm);  // cell (5, 5) spans 0-2 mm in x and z
}

// Simple cubic spheres (radius a/2) whose top layer reaches y = 0; in the top layer only every
// other sphere, so the top layer's share shows in φ near the surface.
Particles cubic_bed(double a, int layers, int half_width) {
  Particles g;
  std::int64_t id = 0;
  for (int j = 0; j < layers; ++j) {
    for (int i = -half_width; i <= half_width; ++i) {
      for (int k = -half_width; k <= half_width; ++k) {
        if (j == 0 && (i + k) % 2 != 0) continue;
        g.add(id++, Vec3(i * a, -0.5 * a - j * a, k * a), 0.5 * a, 2600);
      }
    }
  }
  return g;
}

TEST(NearSurfacePackingFraction, CountsTheSpheresOfTheTopLayersUnderTheImpactPoint) {
  const double a = 1 * kMm, cx = 0.3 * kMm, cz = 0.2 * kMm, radius = 8 * kMm, depth = 4 * a;
  const Particles g = cubic_bed(a, 8, 12);
  // Whole spheres in the slab [-4a, 0] whose centres lie in the disc: their volume over the
  // cylinder's is φ exactly (the profile integrates sphere sections; sampling it at dy = a/50
  // errs by ~(dy/a)^2).
  double inside = 0;
  for (std::size_t n = 0; n < g.owned(); ++n) {
    const Vec3& x = g.position[n];
    const double du = x.x() - cx, dv = x.z() - cz;
    if (du * du + dv * dv <= radius * radius && x.y() > -depth) inside += 1;
  }
  const double sphere = 4.0 / 3.0 * M_PI * std::pow(0.5 * a, 3);
  const double expected = inside * sphere / (M_PI * radius * radius * depth);
  const double phi = near_surface_packing_fraction(g, cx, cz, radius, 0.0, depth, a / 50);
  EXPECT_NEAR(phi, expected, 0.01 * expected);
  EXPECT_LT(phi, 0.95 * M_PI / 6);  // the sparse top layer lowers it below the bulk π/6
}

// A record at 1 µs steps: V_y = v0 + t / t_scale, and a_y = A during [500, 650) µs, else 0.
ProjectileProbe synthetic_record(double v0, double t_scale, double pulse) {
  const Vec3 gravity(0, -9.81, 0);
  ProjectileProbe probe(1e-4, gravity);
  ProjectileState p = ProjectileState::make(0.015, 7865);
  for (int k = 0; k < 2000; ++k) {
    const double t = k * 1e-6;
    p.velocity = Vec3(0, v0 + t / t_scale, 0);
    p.position = Vec3(0, p.radius - 1e-3 * t, 0);
    const double a = (k >= 500 && k < 650) ? pulse : 0.0;
    p.contact_force = Vec3(0, p.mass * (a + 9.81), 0);
    probe.observe(p, t, k);
  }
  return probe;
}

TEST(ProjectileObservables, StoppingTimeIsCensoredWhenVyNeverReachesZero) {
  const ImpactObservables o =
      projectile_observables(synthetic_record(-1.0, 1e9, 0.0), 1.0, 9.81, 1e-4);
  EXPECT_TRUE(o.stopping_time_censored);
  EXPECT_NEAR(o.stopping_time, 1999e-6, 1e-12);  // the record's end, a lower bound
  const ImpactObservables stopped =
      projectile_observables(synthetic_record(-1.0, 1e-3, 0.0), 1.0, 9.81, 1e-4);
  EXPECT_FALSE(stopped.stopping_time_censored);
  EXPECT_NEAR(stopped.stopping_time, 1e-3, 1e-9);  // V_y = -1 + t / 1 ms
}

TEST(ProjectileObservables, PeakAccelerationOfAPulseForEachWindow) {
  const double pulse = 100.0, g = 9.81;  // 150 µs at A
  const ImpactObservables o =
      projectile_observables(synthetic_record(-1.0, 1e9, pulse), 1.0, g, 1e-4);
  EXPECT_NEAR(o.peak_acceleration_50us_g, pulse / g, 1e-9);
  EXPECT_NEAR(o.peak_acceleration_100us_g, pulse / g, 1e-9);
  EXPECT_NEAR(o.peak_acceleration_200us_g, 0.75 * pulse / g, 1e-9);  // the pulse fills 150 of 200
  EXPECT_DOUBLE_EQ(o.peak_acceleration_g, o.peak_acceleration_100us_g);
}

}  // namespace
}  // namespace crater
