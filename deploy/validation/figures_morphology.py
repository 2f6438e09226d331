"""The paper's results 1 and 2: the crater diameter D_c and the penetration depth δ against the
total drop H (and V_p), by packing fraction, with the literature's correlations and the
paper's δ φ^n collapse. Each function draws one figure; the numbers quoted are fitted per bed
in report.py."""
import matplotlib.pyplot as plt
import numpy as np

from crater_client import scaling
from figure_style import errorbar, log_ticks, packing_colour, save
from validation_data import GRAIN_DENSITY, GRAVITY, HEIGHT, PROJECTILE_DENSITY, SETTLING_FRICTION, \
    by_packing, point_stats

PAPER_N = 4.5


def _colour(group):
    return packing_colour(group[SETTLING_FRICTION].iloc[0])


def guide(ax, x, y, exponent, label, style="0.5", scale=1.0):
    """A line y ∝ x^exponent through the geometric middle of the points (x, y), for the eye."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    keep = (x > 0) & (y > 0)
    if not keep.any():
        return
    x0, y0 = np.exp(np.mean(np.log(x[keep]))), np.exp(np.mean(np.log(y[keep])))
    xs = np.geomspace(x[keep].min(), x[keep].max(), 20)
    ax.plot(scale * xs, scale * y0 * (xs / x0) ** exponent, color=style, ls="-", lw=2.5, alpha=0.5, label=label)


def crater_diameter(runs, d_col, mu_rep, out):
    """Result 1: D_c against H by φ, Uehara's line and an H^{1/4} guide, log axes."""
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for label, group in by_packing(runs):
        stats = point_stats(group, [HEIGHT], ["H_m", d_col])
        errorbar(ax, 1e3 * stats["H_m_mean"], stats, d_col, label, 1e3, color=_colour(group))
    d_p = runs["projectile_diameter_m"].iloc[0]
    h = np.geomspace(runs["H_m"].min(), runs["H_m"].max(), 50)
    ax.plot(1e3 * h, 1e3 * scaling.uehara_diameter(PROJECTILE_DENSITY, GRAIN_DENSITY, mu_rep, d_p, h),
            "k--", lw=1, label=f"Uehara et al. (μ_rep = {mu_rep:.2f})")
    guide(ax, runs["H_m"], runs[d_col], 0.25, "$\\propto H^{1/4}$", scale=1e3)
    ax.set(xscale="log", yscale="log", xlabel="H = h + δ (mm)", ylabel="$D_c$ (mm)")
    log_ticks(ax)
    ax.legend(fontsize=8)
    save(fig, out, "crater_diameter_vs_H.png")


def depth(runs, mu_rep, out):
    """Result 2: δ against H with the three correlations, and δ against V_p, by φ."""
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    for label, group in by_packing(runs):
        stats = point_stats(group, [HEIGHT], ["H_m", "impact_speed_m_s", "penetration_depth_m"])
        errorbar(ax1, 1e3 * stats["H_m_mean"], stats, "penetration_depth_m", label, 1e3, color=_colour(group))
        errorbar(ax2, stats["impact_speed_m_s_mean"], stats, "penetration_depth_m", label, 1e3, color=_colour(group))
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
    log_ticks(ax1)
    ax2.set(xlabel="$V_p$ (m/s)", ylabel="δ (mm)")
    for ax in (ax1, ax2):
        ax.legend(fontsize=8)
    save(fig, out, "depth_vs_H_and_Vp.png")


def depth_and_crater_vs_speed(runs, d_col, out):
    """δ and D_c against V_p on log axes over every drop height (2.5 mm to 2 m in the new study),
    with δ ∝ V_p and D_c ∝ V_p^{1/2} through the loosest beds' lowest point: the paper's
    δ(V_p) turning non-linear at high V_p shows as a bend away from the line."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    first = True
    for label, group in by_packing(runs):
        stats = point_stats(group, [HEIGHT], ["impact_speed_m_s", "penetration_depth_m", d_col])
        for ax, name, exponent in zip(axes, ("penetration_depth_m", d_col), (1.0, 0.5)):
            errorbar(ax, stats["impact_speed_m_s_mean"], stats, name, label, 1e3, color=_colour(group))
            if first:
                v0, y0 = stats["impact_speed_m_s_mean"].iloc[0], 1e3 * stats[f"{name}_mean"].iloc[0]
                v = np.geomspace(runs["impact_speed_m_s"].min(), runs["impact_speed_m_s"].max(), 20)
                ax.plot(v, y0 * (v / v0) ** exponent, "k:", lw=1, label=f"$\\propto V_p^{{{exponent:g}}}$")
        first = False
    axes[0].set(ylabel="δ (mm)")
    axes[1].set(ylabel="$D_c$ (mm)")
    for ax in axes:
        ax.set(xscale="log", yscale="log", xlabel="$V_p$ (m/s)")
        log_ticks(ax)
        ax.legend(fontsize=8)
    save(fig, out, "depth_crater_vs_Vp.png")


def collapse(runs, n_fit, out):
    """Result 2's collapse: δ φ^{9/2} (the paper's n) beside δ φ^n at the fitted n, against H."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=False)
    for ax, n, title in zip(axes, (PAPER_N, n_fit), ("the paper's n = 9/2", f"fitted n = {n_fit:.2f}")):
        if not np.isfinite(n):
            ax.set_title(f"{title}: no fit")
            continue
        for label, group in by_packing(runs):
            g = group.assign(collapsed=group["penetration_depth_m"] * group["packing_fraction"] ** n)
            stats = point_stats(g, [HEIGHT], ["H_m", "collapsed"])
            errorbar(ax, stats["H_m_mean"], stats, "collapsed", label, color=_colour(group))
        ax.set(xscale="log", yscale="log", xlabel="H (m)", ylabel=f"δ φ^{n:.2f} (m)", title=title)
        log_ticks(ax, "x")
        ax.legend(fontsize=8)
    save(fig, out, "depth_collapse.png")
