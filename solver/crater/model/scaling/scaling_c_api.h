/* The scaling laws of crater/model/scaling/ behind a C ABI of plain doubles, built as the shared
 * library crater_scaling so that the Python analysis (crater_client.scaling, through ctypes) calls
 * the very functions the auto-sizing uses instead of a second implementation. Each function is
 * documented in the C++ header named beside it; SI units. A function whose law has no value for
 * its arguments (the Lambert function below -1/e) returns NaN instead of throwing. */
#ifndef CRATER_SCALING_C_API_H
#define CRATER_SCALING_C_API_H

#if defined(__GNUC__)
#define CRATER_SCALING_API __attribute__((visibility("default")))
#else
#define CRATER_SCALING_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* Bumped when a signature changes; the Python module refuses a library of another version. */
#define CRATER_SCALING_ABI_VERSION 1
CRATER_SCALING_API int crater_scaling_abi_version(void);

/* lambert_w.hpp */
CRATER_SCALING_API double crater_lambert_w0(double x);

/* impact_scales.hpp */
CRATER_SCALING_API double crater_sphere_mass(double density, double diameter);
CRATER_SCALING_API double crater_free_fall_speed(double drop_height, double gravity);
CRATER_SCALING_API double crater_inverse_froude(double diameter, double impact_speed,
                                                double gravity);
CRATER_SCALING_API double crater_goldman_umbanhowar_time(double projectile_density,
                                                         double grain_density, double diameter,
                                                         double gravity);

/* crater_size_laws.hpp */
CRATER_SCALING_API double crater_uehara_diameter(double projectile_density, double grain_density,
                                                 double repose_friction, double diameter,
                                                 double total_drop);
CRATER_SCALING_API double crater_uehara_depth(double projectile_density, double grain_density,
                                              double repose_friction, double diameter,
                                              double total_drop);
/* out[6] = {A, σ_A, β, σ_β, λ, σ_λ} as Seguin et al. quote them. */
CRATER_SCALING_API void crater_seguin_constants(double* out);
CRATER_SCALING_API double crater_seguin_depth(double projectile_density, double grain_density,
                                              double diameter, double total_drop, double prefactor,
                                              double density_exponent, double drop_exponent);
CRATER_SCALING_API double crater_collapse_variable(double diameter, double total_drop);
CRATER_SCALING_API double crater_collapsed_depth(double depth, double packing_fraction, double n);

/* katsuragi_durian.hpp */
CRATER_SCALING_API double crater_katsuragi_d1(double projectile_density, double grain_density,
                                              double repose_friction, double diameter);
CRATER_SCALING_API double crater_katsuragi_kappa(double projectile_density, double grain_density,
                                                 double repose_friction, double diameter,
                                                 double gravity);
CRATER_SCALING_API double crater_katsuragi_xi(double mass, double d1);
CRATER_SCALING_API double crater_katsuragi_depth(double mass, double d1, double kappa,
                                                 double impact_speed, double gravity);
CRATER_SCALING_API double crater_katsuragi_drag(double mass, double d1, double kappa, double speed,
                                                double depth);
CRATER_SCALING_API double crater_katsuragi_inertial_acceleration(double d1, double speed);
CRATER_SCALING_API double crater_inertial_acceleration(double acceleration, double depth,
                                                       double kappa, double mass, double gravity);

/* expected_crater.hpp, the auto-sizing's numbers: out[4] = {δ_Katsuragi, δ_Uehara, D_c Uehara,
 * H = h + δ_Katsuragi}. Returns 0, or -1 (out all NaN) where the laws have no value. */
CRATER_SCALING_API int crater_expected_crater(double projectile_diameter, double projectile_density,
                                              double grain_density, double repose_friction,
                                              double drop_height, double impact_speed,
                                              double gravity, double* out);

#ifdef __cplusplus
}
#endif

#endif /* CRATER_SCALING_C_API_H */
