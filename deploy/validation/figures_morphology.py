"""The paper's results 1 and 2: the crater diameter D_c and the penetration depth δ against the
total drop H (and V_p), by packing fraction, with the literature's correlations and the
paper's δ φ^n collapse. Each function draws one figure and returns the numbers the report
quotes."""
import matplotlib.pyplot as plt
import numpy as np

from crater_client import fits, scaling
from figure_style import errorbar, save
from validation_data import GRAIN_DENSITY, GRAVITY, HEIGHT, PROJECTILE_DENSITY, SETTLING_FRICTION, \
    by_packing, point_stats


def point_labels(runs):
    """The study point of each run (nominal φ and h): the replicas the fits' bootstrap resamples."""
    return runs[HEIGHT].astype(str) + "/" + runs[SETTLING_FRICTION].astype(str)


def _fit_each_packing(runs, y):
    """Power-law fits y = A H^b per packing and over all (bootstrap over replicas per point)."""
    found = {label: fits.fit_power_law(group["H_m"], group[y], groups=group[HEIGHT])
             for label, group in by_packing(runs)}
    found["all φ"] = fits.fit_power_law(runs["H_m"], runs[y], groups=point_labels(runs))
    return found


def crater_diameter(runs, mu_rep, out):
    """Result 1: D_c against H by φ, Uehara's line; b of D_c ∝ H^b per φ and pooled."""
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for label, group in by_packing(runs):
        stats = point_stats(group, [HEIGHT], ["H_m", "crater_diameter_m"])
        errorbar(ax, 1e3 * stats["H_m_mean"], stats, "crater_diameter_m", label, 1e3)
    d_p = runs["projectile_diameter_m"].iloc[0]
    h = np.geomspace(runs["H_m"].min(), runs["H_m"].max(), 50)
    ax.plot(1e3 * h, 1e3 * scaling.uehara_diameter(PROJECTILE_DENSITY, GRAIN_DENSITY, mu_rep, d_p, h),
            "k--", lw=1, label=f"Uehara et al. (μ_rep = {mu_rep:.2f})")
    ax.set(xscale="log", yscale="log", xlabel="H = h + δ (mm)", ylabel="$D_c$ (mm)")
    ax.legend(fontsize=8)
    save(fig, out, "crater_diameter_vs_H.png")
    return _fit_each_packing(runs, "crater_diameter_m")


def depth(runs, mu_rep, out):
    """Result 2: δ against H with the three correlations, and δ against V_p, by φ."""
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    for label, group in by_packing(runs):
        stats = point_stats(group, [HEIGHT], ["H_m", "impact_speed_m_s", "penetration_depth_m"])
        errorbar(ax1, 1e3 * stats["H_m_mean"], stats, "penetration_depth_m", label, 1e3)
        errorbar(ax2, stats["impact_speed_m_s_mean"], stats, "penetration_depth_m", label, 1e3)
    d_p, m_p = runs["projectile_diameter_m"].iloc[0], runs["projectile_mass_kg"].iloc[0]
    h = np.geomspace(runs["H_m"].min(), runs["H_m"].max(), 50)
    d1, kappa = scaling.katsuragi_constants(PROJECTILE_DENSITY, GRAIN_DENSITY, mu_rep, d_p, GRAVITY)
    drop = np.geomspace(runs[HEIGHT].min(), runs[HEIGHT].max(), 50)
    delta_k = scaling.katsuragi_depth(m_p, d1, kappa, scaling.free_fall_speed(drop, GRAVITY), GRAVITY)
    ax1.plot(1e3 * h, 1e3 * scaling.uehara_depth(PROJECTILE_DENSITY, GRAIN_DENSITY, mu_rep, d_p, h), "k--", lw=1,
             label="Uehara et al.")
    ax1.plot(1e3 * (drop + delta_k), 1e3 * delta_k, "k:", lw=1.2, label="Katsuragi & Durian")
    ax1.plot(1e3 * h, 1e3 * scaling.seguin_depth(PROJECTILE_DENSITY, GRAIN_DENSITY, d_p, h, limit="lower"), "k-.",
             lw=1, label="Seguin et al. (lower limit, as the paper)")
    ax1.set(xscale="log", yscale="log", xlabel="H = h + δ (mm)", ylabel="δ (mm)")
    ax2.set(xlabel="$V_p$ (m/s)", ylabel="δ (mm)")
    for ax in (ax1, ax2):
        ax.legend(fontsize=8)
    save(fig, out, "depth_vs_H_and_Vp.png")
    return _fit_each_packing(runs, "penetration_depth_m")


def collapse(runs, out):
    """Result 2's collapse: n minimising the scatter of δ φ^n about one power law in H, then
    δ φ^n against H and against D_p^{2/3} H^{1/3}."""
    fit = fits.fit_collapse_exponent(runs["penetration_depth_m"], runs["packing_fraction"], runs["H_m"],
                                        groups=point_labels(runs))
    d_p = runs["projectile_diameter_m"].iloc[0]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for label, group in by_packing(runs):
        g = group.assign(collapsed=group["penetration_depth_m"] * group["packing_fraction"] ** fit.n,
                         uehara_x=scaling.collapse_variable(d_p, group["H_m"]))
        stats = point_stats(g, [HEIGHT], ["H_m", "uehara_x", "collapsed"])
        for ax, x in zip(axes, ("H_m", "uehara_x")):
            errorbar(ax, stats[f"{x}_mean"], stats, "collapsed", label)
    axes[0].set(xscale="log", yscale="log", xlabel="H (m)", ylabel=f"δ φ^{fit.n:.2f} (m)")
    axes[1].set(xscale="log", yscale="log", xlabel="$D_p^{2/3} H^{1/3}$ (m)", ylabel=f"δ φ^{fit.n:.2f} (m)")
    for ax in axes:
        ax.legend(fontsize=8, title=f"n = {fit.n:.2f} ± {fit.n_sigma:.2f}")
    save(fig, out, "depth_collapse.png")
    return fit

