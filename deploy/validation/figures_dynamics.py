"""The paper's results 3-6: the projectile's deceleration (a_y(t), its peak against V_p², the
inertial part against Katsuragi's drag), the stopping time against t_o, V_y(t) and the rebound,
and the granular temperature below and above the projectile before the rebound."""
import matplotlib.pyplot as plt
import numpy as np

from crater_client import fits, scaling
from figure_style import errorbar, packing_colour, save
from validation_data import GRAIN_DENSITY, GRAVITY, HEIGHT, PROJECTILE_DENSITY, SETTLING_FRICTION, \
    by_packing, first_replica, loosest, packing_label, point_stats, read_series

# The paper's Katsuragi constants (its figure 7c): κ = 37.6287 kg/s², d₁ = 0.0189 m.
PAPER_KAPPA, PAPER_D1 = 37.6287, 0.0189
# The paper's result 5 holds for V_p ≥ 0.99 m/s (here h ≥ 0.05 m).
FAST_IMPACT = 0.99
FIRST_BED = "the first bed (lowest seed), struck on the axis"


def series_by_height(collected, runs):
    """{h: Series} of the loosest beds' first replica, one curve per drop height."""
    found = {}
    for _, row in first_replica(loosest(runs)).sort_values(HEIGHT).iterrows():
        path = collected.result(row["job_id"])
        if path is not None:
            found[row[HEIGHT]] = read_series(path)
    return found


def deceleration(curves, runs, peak, out):
    """Result 3: a_y/g against t for several h on a symmetric-log axis (linear within ±2 g: the
    stop's discontinuity and the sign inversion before it show beside a 200 g peak), and
    a_y,peak against V_p² by φ on log axes with a line ∝ V_p²."""
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    for h, s in curves.items():
        ax1.plot(1e3 * s.t, s.a / GRAVITY, lw=0.7, label=f"h = {h:g} m")
    ax1.set_yscale("symlog", linthresh=2.0)
    ax1.axhline(0, color="0.6", lw=0.5)
    ax1.set(xlabel="t (ms)", ylabel="$a_y/g$ (symlog, linear within ±2)",
            title=f"loosest beds ({packing_label(runs, runs[SETTLING_FRICTION].max())}), first bed, on the axis",
            )
    ax1.title.set_fontsize(8)
    if curves:
        ax1.legend(fontsize=7)
    for label, group in by_packing(runs):
        stats = point_stats(group, [HEIGHT], ["v2", peak])
        errorbar(ax2, stats["v2_mean"], stats, peak, label, color=packing_colour(group[SETTLING_FRICTION].iloc[0]))
    v2 = np.geomspace(runs["v2"].min(), runs["v2"].max(), 20)
    anchor = runs.loc[runs["v2"].idxmax(), peak]
    ax2.plot(v2, anchor * v2 / v2.max(), "k:", lw=1, label=r"$\propto V_p^2$")
    ax2.set(xscale="log", yscale="log", xlabel="$V_p^2$ (m²/s²)", ylabel="$a_{y,peak}/g$")
    ax2.legend(fontsize=8)
    save(fig, out, "deceleration.png")


def inertial_drag_per_bed(collected, loose, m_p, out):
    """Result 4: ξ, κ of a_y + g = V²/d₁ + (κ/m_p) y fitted to each loosest bed's runs (all its
    heights and impact points with a result file), and the figure: a_y,inertial (the paper's κ)
    against V² for the first bed on the axis, with the fitted and Katsuragi's lines. Returns
    ({seed: KatsuragiFit}, what the dots are)."""
    per_bed, drawn_seed = {}, None
    fig, ax = plt.subplots(figsize=(6, 4.2))
    v2_max = 0.0
    for seed, bed in loose.groupby("seed"):
        samples = []
        for _, row in bed.sort_values(HEIGHT).iterrows():
            path = collected.result(row["job_id"])
            if path is None:
                continue
            s = read_series(path)
            moving = (s.t > 0) & (s.v < 0) & (s.t < s.summary["stopping_time_s"])
            samples.append((s.a[moving], s.depth[moving], s.v[moving], np.full(moving.sum(), row["job_id"])))
            on_axis = abs(row["impact_x_m"]) < 1e-9 and abs(row["impact_z_m"]) < 1e-9
            if (drawn_seed is None or drawn_seed == seed) and on_axis:
                drawn_seed = seed
                inertial = scaling.inertial_acceleration(s.a[moving], s.depth[moving], PAPER_KAPPA, m_p, GRAVITY)
                ax.plot(s.v[moving] ** 2, inertial, ".", ms=1.5, alpha=0.5, label=f"h = {row[HEIGHT]:g} m")
                v2_max = max(v2_max, float((s.v[moving] ** 2).max(initial=0)))
        if len(samples) >= 2:
            a, y, v, run = (np.concatenate(p) for p in zip(*samples))
            per_bed[seed] = fits.fit_katsuragi_drag(a, y, -v, mass=m_p, g=GRAVITY, runs=run, n_boot=50)
    v2 = np.linspace(0, v2_max or 1.0, 20)
    ax.plot(v2, scaling.katsuragi_inertial_acceleration(PAPER_D1, np.sqrt(v2)), "k--", label="Katsuragi et al. ($d_1$ = 0.0189 m)")
    if per_bed:
        d1 = float(np.mean([f.d1 for f in per_bed.values()]))
        ax.plot(v2, v2 / d1, "k-", lw=1.2, label=f"fit, mean of {len(per_bed)} beds ($d_1$ = {d1:.4f} m)")
    ax.set(xlabel="$V^2$ (m²/s²)", ylabel="$a_{y,inertial}$ (m/s²)", title=f"dots: bed seed {drawn_seed}, on the axis")
    ax.legend(fontsize=7, markerscale=5)
    save(fig, out, "inertial_drag.png")
    return per_bed, f"bed seed {drawn_seed}'s runs struck on the axis, one colour per h"


def stopping_time(runs, censored_flag, d_p, out):
    """Result 5: t_c and t_90 against V_p by φ, with 95 % intervals over beds, and Goldman &
    Umbanhowar's t_o. A censored t_c (the run ended before V_y reached zero) is no measurement:
    it is left out of the means and drawn as an open triangle at its lower bound. Returns t_o."""
    t_o = scaling.goldman_umbanhowar_time(PROJECTILE_DENSITY, GRAIN_DENSITY, d_p, GRAVITY)
    clean = runs.assign(stopping_time_s=runs["stopping_time_s"].where(~censored_flag))
    fig, ax = plt.subplots(figsize=(6.5, 4.4))
    for label, group in by_packing(clean):
        colour = packing_colour(group[SETTLING_FRICTION].iloc[0])
        stats = point_stats(group, [HEIGHT], ["impact_speed_m_s", "stopping_time_s", "stopping_time_90_s"])
        errorbar(ax, stats["impact_speed_m_s_mean"], stats, "stopping_time_s", f"$t_c$, {label}", 1e3, color=colour)
        errorbar(ax, stats["impact_speed_m_s_mean"], stats, "stopping_time_90_s", f"$t_{{90}}$, {label}", 1e3,
                 color=colour, marker="x", ls=":", lw=0.8)
        cut = runs.loc[group.index][censored_flag.loc[group.index]]
        if len(cut):
            ax.plot(cut["impact_speed_m_s"], 1e3 * cut["stopping_time_s"], "^", mfc="none", color=colour,
                    label=f"$t_c$ censored, lower bound ({label})")
    ax.axhline(1e3 * t_o, color="k", ls="--", lw=1, label=f"$t_o$ = {1e3 * t_o:.1f} ms")
    ax.set(xlabel="$V_p$ (m/s)", ylabel="time (ms)")
    ax.legend(fontsize=6)
    save(fig, out, "stopping_time.png")
    return t_o


def velocity_and_rebound(curves, runs, out):
    """Results 5-6: V_y(t) with the rebound zoomed, and Δy_rebound/D_p against H by φ."""
    fig, (ax1, ax2, ax3) = plt.subplots(1, 3, figsize=(15, 4.2))
    for h, s in curves.items():
        ax1.plot(1e3 * s.t, s.v, lw=0.8, label=f"h = {h:g} m")
        late = s.t > 0.6 * s.summary["stopping_time_s"]
        ax2.plot(1e3 * s.t[late], s.v[late], lw=0.8)
    ax2.axhline(0, color="k", lw=0.5)
    ax2.set_ylim(-0.05, 0.05)
    ax1.set(xlabel="t (ms)", ylabel="$V_y$ (m/s)", title=f"loosest beds, {FIRST_BED}")
    ax1.title.set_fontsize(8)
    ax2.set(xlabel="t (ms)", ylabel="$V_y$ (m/s), zoomed on the stop")
    if curves:
        ax1.legend(fontsize=8)
    d_p = runs["projectile_diameter_m"].iloc[0]
    for label, group in by_packing(runs):
        stats = point_stats(group, [HEIGHT], ["H_m", "rebound_m"])
        errorbar(ax3, stats["H_m_mean"], stats, "rebound_m", label, 1 / d_p, color=packing_colour(group[SETTLING_FRICTION].iloc[0]))
    ax3.set(xscale="log", xlabel="H (m)", ylabel="$Δy_{rebound}/D_p$")
    ax3.legend(fontsize=8)
    save(fig, out, "velocity_rebound.png")
