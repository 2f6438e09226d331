// Crater diameter and penetration depth as power laws of the total drop distance H = h + δ, the
// correlations the paper compares its Figs. morphology and morphology2 with (PHYSICS.md,
// "Correlations from the literature"). SI units; μ_rep is the tangent of the angle of repose.
#pragma once

namespace crater::scaling {

// Uehara, Ambroso, Ojha & Durian, Phys. Rev. Lett. 90, 194301 (2003); the paper's Eq. Dc_uehara:
// D_c = 0.90 (ρ_p/(ρ μ_rep²))^{1/4} D_p^{3/4} H^{1/4}.
double uehara_diameter(double projectile_density, double grain_density, double repose_friction,
                       double diameter, double total_drop);

// Uehara et al. (2003); the paper's Eq. eq_uehara: δ = 0.14 (ρ_p/(ρ μ_rep²))^{1/2} D_p^{2/3}
// H^{1/3}.
double uehara_depth(double projectile_density, double grain_density, double repose_friction,
                    double diameter, double total_drop);

// Seguin, Bertho, Gondret & Crassous, EPL 88, 44002 (2009); the paper's Eq. eq_seguin:
// δ/D_p = A (ρ_p/ρ)^β (H/D_p)^λ. The constants are quoted with their uncertainties; the paper's
// Fig. morphology(b) plots the lower limits (value − uncertainty).
struct SeguinConstants {
  double prefactor = 0.37, prefactor_sigma = 0.01;                // A
  double density_exponent = 0.61, density_exponent_sigma = 0.02;  // β
  double drop_exponent = 0.40, drop_exponent_sigma = 0.04;        // λ
  // Each constant at its value − uncertainty, as the paper plotted.
  SeguinConstants lower_limits() const;
};

double seguin_depth(double projectile_density, double grain_density, double diameter,
                    double total_drop, const SeguinConstants& constants = {});

// The paper's ad hoc collapse (its Eq. proposed_fitting): δ φ^n ∝ D_p^{2/3} H^{1/3}, n = 9/2
// (4.74 "slightly better"). These are the two axes of its Fig. morphology2(b); n is fitted by the
// analysis (crater_client.fits.fit_collapse_exponent).
double collapse_variable(double diameter, double total_drop);             // D_p^{2/3} H^{1/3}
double collapsed_depth(double depth, double packing_fraction, double n);  // δ φ^n

}  // namespace crater::scaling
