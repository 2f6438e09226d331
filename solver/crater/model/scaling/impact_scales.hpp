// The scales of a sphere dropped onto a granular bed that the scaling laws are written in
// (PHYSICS.md, "Correlations from the literature" and its worked values). SI units throughout.
#pragma once

namespace crater::scaling {

// m_p = ρ_p π D_p³ / 6.
double sphere_mass(double density, double diameter);

// V_p = (2 g h)^{1/2}: the speed at the surface after a free fall from h (no air drag).
double free_fall_speed(double drop_height, double gravity);

// Fr⁻¹ = g D_p / V_p², the inverse Froude number of PHYSICS.md's worked table.
double inverse_froude(double diameter, double impact_speed, double gravity);

// Goldman & Umbanhowar's stopping-time scale (Goldman & Umbanhowar, Phys. Rev. E 77, 021308,
// 2008; the paper's Sec. on Fig. drag2): t_o = (ρ_p/ρ)^{1/4} (D_p/(2g))^{1/2}. The paper's
// text prints (ρ_p/ρ_p)^{1/4}, a typo: its t_o = 0.0365 s needs ρ_p/ρ = 7865/2600.
double goldman_umbanhowar_time(double projectile_density, double grain_density, double diameter,
                               double gravity);

}  // namespace crater::scaling
