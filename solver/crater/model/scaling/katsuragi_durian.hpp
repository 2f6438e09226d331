// Katsuragi & Durian's drag on a sphere penetrating a granular bed and the penetration depth it
// implies (PHYSICS.md, "Correlations from the literature"; the paper's Eqs. Eq:intruder,
// eq_katsuragi, eq_katsuragi2 and eq_ainertial). y is the penetration depth (positive down),
// V = dy/dt, forces and accelerations positive upward; SI units.
#pragma once

namespace crater::scaling {

// The drag F = ξ V² + κ y with ξ = m_p/d₁ (Katsuragi & Durian, Nature Physics 3, 420, 2007).
struct KatsuragiConstants {
  double d1 = 0.0;     // inertial length d₁ (m)
  double kappa = 0.0;  // frictional stiffness κ (N/m)
};

// The constants as functions of μ_rep (Katsuragi & Durian's drag-force scaling, the paper's
// ref. Katsuragi2 and its Eq. eq_katsuragi2): d₁/D_p = (0.25/μ_rep)(ρ_p/ρ) and
// κ D_p/(m_p g) = 12 μ_rep (ρ/ρ_p)^{1/2}, m_p the sphere's mass. At μ_rep = 0.6, ρ_p = 7865,
// ρ = 2600, D_p = 15 mm they are the paper's κ = 37.6287 N/m and d₁ = 0.0189 m.
KatsuragiConstants katsuragi_constants(double projectile_density, double grain_density,
                                       double repose_friction, double diameter, double gravity);

// ξ = m_p/d₁ (kg/m), the inertial coefficient of the drag.
double katsuragi_xi(double mass, double d1);

// The depth at rest, solving m dV/dt = m g − ξ V² − κ y from V = V_p at y = 0 (Eq. eq_katsuragi):
// 2δ/d₁ = 1 + 2 m_p g/(κ d₁) + W₀((2 m_p V_p² − 2 m_p g d₁ − κ d₁²) / (κ d₁² e^{1 + 2 m_p g/(κ
// d₁)})).
double katsuragi_depth(double mass, const KatsuragiConstants& k, double impact_speed,
                       double gravity);

// The drag force F = m_p V²/d₁ + κ y (N, upward while the sphere moves down).
double katsuragi_drag(double mass, const KatsuragiConstants& k, double speed, double depth);

// The model's inertial deceleration, ξ V²/m_p = V²/d₁: what the paper's Fig. drag(c) draws as
// Katsuragi's line against V².
double katsuragi_inertial_acceleration(double d1, double speed);

// The measured inertial deceleration (Eq. eq_ainertial): a_y,inertial = a_y + g − (κ/m_p) y, the
// sphere's upward acceleration a_y = F_p/m_p with its weight and the model's frictional term
// removed; Katsuragi's model predicts it equals V²/d₁.
double inertial_acceleration(double acceleration, double depth, double kappa, double mass,
                             double gravity);

}  // namespace crater::scaling
