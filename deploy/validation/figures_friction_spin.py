"""The paper's results 7 and 8: the four friction cases, and the projectile's spin."""
import dataclasses
import math

import matplotlib.colors
import matplotlib.ticker
import matplotlib.pyplot as plt
import matplotlib.transforms
import numpy as np
import pandas as pd

import top_view
from figure_style import errorbar, log_ticks, save
from validation_data import GRAVITY, HEIGHT, first_replica, point_stats, read_series
from verdicts import per_bed_power_law

FRICTION = "friction"  # the case axis of deploy/studies/validation_friction.json
SPIN = "spin"          # the case axis of deploy/studies/validation_spin.json
ALL_ON, ALL_OFF = "mu != 0 (all on)", "mu = 0 (all off, rolling too)"
CASE_COLOURS = ["tab:blue", "tab:red", "tab:olive", "tab:cyan"]
# Without friction the projectile creeps on (~1 cm/s after 0.1 s) and may never reach V_y = 0,
# so t_c is then censored; t_90 (90 % of the final depth) is shown beside it.
FRICTION_TIMES = "stopping_time_90_s"
TOP_VIEW_CAPTION = ("The final bed from above: the height of the surface a camera looking down would see (each grain's "
                    "spherical cap, on 0.5 mm cells) on a two-slope scale: "
                    "blue below the initial surface down to the crater's bottom, red above it up to the rim's height "
                    "(the 99.5th percentile of the surface), so the rim and any corona piled to one side show. "
                    "Spin about x, y and z at K_ω/K_v = 1, the first bed struck on the axis.")


@dataclasses.dataclass
class BottomCensored:
    """Runs the container's bottom decided (validation_data.near_bottom): `near`, a boolean
    Series over the finished runs (stopped within a D_p of it), and `reached`, the members that
    FAILED with the projectile at the bottom (their δ is at least the bed's depth, in their reason)."""
    near: pd.Series
    reached: pd.DataFrame

    def reached_depths(self):
        """(h, the bed's depth) of each member that reached the bottom."""
        depth = self.reached["reason"].str.extract(r"the bed \(([\d.eE+-]+) m\)")[0].astype(float)
        return self.reached[HEIGHT].to_numpy(), depth.to_numpy()


def bottom_marks(ax, runs, bottom, case, colour):
    """Open downward triangles at the δ of runs that stopped near the bottom and filled ones at the
    bed's depth for those that reached it: lower bounds of a semi-infinite bed's δ, not data."""
    near = runs[bottom.near.loc[runs.index]]
    ax.plot(near[HEIGHT], 1e3 * near["penetration_depth_m"], "v", mfc="none", color=colour, ms=7)
    reached = bottom.reached[bottom.reached[FRICTION] == case]
    if len(reached):
        h, depth = BottomCensored(bottom.near, reached).reached_depths()
        ax.plot(h, 1e3 * depth, "v", color=colour, ms=7)


def missing_marks(ax, x, label):
    """Crosses on the axis's bottom edge at `x`: a point where nothing was found (no crater), not
    a value of 0."""
    if len(x):
        blend = matplotlib.transforms.blended_transform_factory(ax.transData, ax.transAxes)
        ax.plot(x, np.full(len(x), 0.03), "x", color="k", ms=8, transform=blend, clip_on=False, label=label)


def friction_cases(collected, runs, d_col, censored_flag, bottom, out):
    """Result 7: δ, D_c (no crater: a cross on the axis), t_c (censored: open triangles at the
    bound, not data) with t_90, and Δy_rebound/D_p against h per case; the runs the bottom
    decided (`bottom`, a BottomCensored) left out of the means, their δ drawn as lower bounds;
    a_y(t) and V_y(t) with and without friction at h = 0.1 m (the first bed, on the axis).
    Returns the frictionless b of D_c ∝ H^b fitted per bed (an Estimate), or None with fewer
    than 3 heights."""
    clean = runs.assign(stopping_time_s=runs["stopping_time_s"].where(~censored_flag))[~bottom.near]
    d_p = runs["projectile_diameter_m"].iloc[0]
    observables = ["penetration_depth_m", d_col, "stopping_time_s", FRICTION_TIMES, "rebound_m", "H_m"]
    fig, axes = plt.subplots(2, 3, figsize=(15, 8.4))
    panels = [(axes[0, 0], "penetration_depth_m", 1e3, "δ (mm)"), (axes[0, 1], d_col, 1e3, "$D_c$ (mm)"),
              (axes[0, 2], "stopping_time_s", 1e3, "$t_c$ (ms; x dotted: $t_{90}$; ▵: censored)"),
              (axes[1, 2], "rebound_m", 1 / d_p, r"$Δy_{rebound}/D_p$")]
    for k, (case, group) in enumerate(clean.groupby(FRICTION, sort=False)):
        colour = CASE_COLOURS[k % len(CASE_COLOURS)]
        stats = point_stats(group, [HEIGHT], observables)
        for ax, name, scale, _ in panels:
            errorbar(ax, stats[HEIGHT], stats, name, case, scale, color=colour)
        errorbar(axes[0, 2], stats[HEIGHT], stats, FRICTION_TIMES, None, 1e3, color=colour, marker="x", ls=":", lw=0.8)
        missing_marks(axes[0, 1], stats.loc[stats[f"{d_col}_mean"].isna(), HEIGHT], None)
        cut = runs.loc[group.index][censored_flag.loc[group.index]]
        axes[0, 2].plot(cut[HEIGHT], 1e3 * cut["stopping_time_s"], "^", mfc="none", color=colour)
        bottom_marks(axes[0, 0], runs[runs[FRICTION] == case], bottom, case, colour)
    axes[0, 1].plot([], [], "kx", label="no crater found")
    axes[0, 0].plot([], [], "kv", mfc="none", label="within a $D_p$ of the bottom (a lower bound)")
    axes[0, 0].plot([], [], "kv", label="bottom reached: the bed's depth (a lower bound)")
    off = clean[(clean[FRICTION] == ALL_OFF)].dropna(subset=[d_col])
    fit = per_bed_power_law(off, HEIGHT, "H_m", d_col)[0] if off[HEIGHT].nunique() >= 3 else None
    if fit is not None and fit.n:
        prefactor = per_bed_power_law(off, HEIGHT, "H_m", d_col)[1].value
        at = off.groupby(HEIGHT)["H_m"].mean().sort_index()  # the fit is in H; the panel's axis is h
        axes[0, 1].plot(at.index, 1e3 * prefactor * at.to_numpy() ** fit.value, "k-", lw=1,
                        label=f"no friction, fit: $D_c \\propto H^{{{fit.value:.2f}}}$")
    for ax, _, _, label in panels:
        ax.set(xscale="log", xlabel="h (m)", ylabel=label)
    axes[0, 2].set_ylim(bottom=0)  # a t_c interval below zero (2 beds, t = 12.7) is cut at 0
    for k, case in enumerate((ALL_ON, ALL_OFF)):
        row = first_replica(runs[(runs[FRICTION] == case) & (runs[HEIGHT] == 0.1)])
        path = collected.result(row["job_id"].iloc[0]) if len(row) else None
        if path is not None:
            s = read_series(path)
            colour = CASE_COLOURS[list(clean[FRICTION].drop_duplicates()).index(case) % len(CASE_COLOURS)]
            axes[1, 0].plot(1e3 * s.t, s.a / GRAVITY, lw=0.7, label=case, color=colour)
            axes[1, 1].plot(1e3 * s.t, s.v, lw=0.8, label=case, color=colour)
    axes[1, 0].set(xlabel="t (ms)", ylabel="$a_y/g$ (h = 0.1 m, first bed, on the axis)")
    axes[1, 1].set(xlabel="t (ms)", ylabel="$V_y$ (m/s, h = 0.1 m, first bed, on the axis)")
    for ax in axes.flat:
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    save(fig, out, "friction_cases.png")
    return fit


def spin_table(spin_runs, no_spin_runs):
    """The spin study's runs with K_w/K_v and the spin axis parsed from the case labels, and the
    height study's h = 0.1 m loosest-bed runs as K_w/K_v = 0."""
    parsed = spin_runs[SPIN].str.extract(r"K_w/K_v = ([\d.]+) about (\w)")
    runs = spin_runs.assign(ratio=parsed[0].astype(float), axis=parsed[1])
    zero = no_spin_runs.assign(ratio=0.0, axis="y")
    return pd.concat([zero, runs], ignore_index=True)


def revolution_y_degrees(collected, job_id):
    path = collected.result(job_id)
    return math.degrees(read_series(path).spin_angle[1]) if path is not None else math.nan


def spin(collected, runs, d_col, out):
    """Result 8: D_c, δ, α_y and Δy_rebound/D_p against K_ω/K_v (about y); δ and D_c by spin
    axis; δ ∝ (K_ω/K_v)^n fitted per bed over K > 0 about y. Returns (the point statistics
    about y, by axis, n's Estimate, the by-axis figure's caption)."""
    runs = runs.assign(alpha_y_deg=[revolution_y_degrees(collected, j) for j in runs["job_id"]])
    observables = ["penetration_depth_m", d_col, "stopping_time_s", "rebound_m", "H_m", "alpha_y_deg"]
    about_y = point_stats(runs[runs["axis"] == "y"], ["ratio"], observables)
    d_p = runs["projectile_diameter_m"].iloc[0]
    fig, axes = plt.subplots(1, 4, figsize=(18, 4))
    panels = [(d_col, 1e3, "$D_c$ (mm)"), ("penetration_depth_m", 1e3, "δ (mm)"),
              ("alpha_y_deg", 1.0, r"$\alpha_y$ (°)"), ("rebound_m", 1 / d_p, r"$Δy_{rebound}/D_p$")]
    for ax, (name, scale, label) in zip(axes, panels):
        errorbar(ax, about_y["ratio"], about_y, name, y_scale=scale)
        ax.set(xlabel=r"$K_\omega/K_v$, spin about y", ylabel=label)
    save(fig, out, "spin.png")
    spinning = runs[(runs["axis"] == "y") & (runs["ratio"] > 0)]
    n_fit = per_bed_power_law(spinning, "ratio", "ratio", "penetration_depth_m")[0]
    spin_fit(spinning, n_fit, out)
    spun = runs[runs["ratio"] > 0]
    no_spin = [runs[runs["ratio"] == 0].assign(axis=a) for a in sorted(spun["axis"].unique())]  # K = 0: every axis's
    by_axis = point_stats(pd.concat([*no_spin, spun]), ["axis", "ratio"], observables)
    caption = spin_by_axis(by_axis, d_col, out)
    return about_y, by_axis, n_fit, caption


def spin_fit(spinning, n_fit, out):
    """δ against K_ω/K_v > 0 about y on log axes with δ ∝ K^n at the per-bed fits' mean n."""
    fig, ax = plt.subplots(figsize=(5.5, 4))
    stats = point_stats(spinning, ["ratio"], ["penetration_depth_m"])
    errorbar(ax, stats["ratio"], stats, "penetration_depth_m", "crater", 1e3)
    if n_fit.n:
        k = stats["ratio"].to_numpy()
        y0 = np.exp(np.mean(np.log(stats["penetration_depth_m_mean"]))) * 1e3
        k0 = np.exp(np.mean(np.log(k)))
        ax.plot(k, y0 * (k / k0) ** n_fit.value, "k--", lw=1, label=f"δ ∝ $(K_ω/K_v)^n$, n = {n_fit.text()}")
    ax.set(xscale="log", yscale="log", xlabel=r"$K_\omega/K_v$ (spin about y)", ylabel="δ (mm)")
    log_ticks(ax)
    ax.legend(fontsize=7)
    save(fig, out, "spin_depth_fit.png")


def spin_by_axis(by_axis, d_col, out):
    """δ and D_c against K_ω/K_v per spin axis where an axis has several K, else at K = 1 (the
    paper: ω_x, ω_z give lower δ than ω_y). Returns the caption."""
    several = by_axis.groupby("axis")["ratio"].nunique()
    several = several[(several > 1) & (several.index != "y")]
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.8))
    for ax, (name, label) in zip(axes, [("penetration_depth_m", "δ (mm)"), (d_col, "$D_c$ (mm)")]):
        if len(several):
            for axis, group in by_axis.groupby("axis"):
                errorbar(ax, group["ratio"], group, name, f"about {axis}", 1e3)
            ax.set(xlabel=r"$K_\omega/K_v$", ylabel=label)
            ax.legend(fontsize=8)
        else:
            at1 = by_axis[by_axis["ratio"] == 1.0]
            ax.bar(at1["axis"], 1e3 * at1[f"{name}_mean"], yerr=1e3 * at1[f"{name}_ci"], capsize=4, color="tab:blue", alpha=0.7)
            ax.set(xlabel=r"spin axis ($K_\omega/K_v$ = 1)", ylabel=label)
    save(fig, out, "spin_by_axis.png")
    if len(several):
        return "δ and D_c against K_ω/K_v for each spin axis (95 % intervals over beds)."
    return ("δ and D_c at K_ω/K_v = 1 for spin about x, y and z: the study has one K for x and z, so each axis cannot "
            "be drawn against K as in the paper.")


def crater_top_views(collected, runs, out):
    """Top views of the final surface for spin about x, y and z at K_w/K_v = 1 (first bed, on the
    axis; top_view.py), on one two-slope colour scale: crater bottom → 0 → rim height."""
    picks = [first_replica(runs[(runs["ratio"] == 1.0) & (runs["axis"] == a)]) for a in ("x", "y", "z")]
    picks = [(a, collected.result(p["job_id"].iloc[0])) for a, p in zip("xyz", picks) if len(p)]
    views = [(a, top_view.read(path)) for a, path in picks if path is not None]
    views = [(a, v) for a, v in views if v is not None]
    if not views:
        return
    heights = np.concatenate([h[np.isfinite(h)] for _, (h, _, _, _) in views])
    rim = max(float(np.percentile(heights, 99.5)), 1e-4)
    # Percentiles, not extremes: a cell at the wall can see a grain deep down between two others.
    bottom = min(float(np.percentile(heights, 0.05)), -rim)
    norm = matplotlib.colors.TwoSlopeNorm(vmin=1e3 * bottom, vcenter=0.0, vmax=1e3 * rim)
    fig, axes = plt.subplots(1, len(views), figsize=(4.5 * len(views) + 1.2, 4.2), squeeze=False, layout="constrained")
    for ax, (axis, (height, origin, cell, centre)) in zip(axes[0], views):
        extent = 1e3 * np.array([origin[0], origin[0] + cell * height.shape[1], origin[1], origin[1] + cell * height.shape[0]])
        image = ax.imshow(1e3 * height, origin="lower", extent=extent, cmap="RdBu_r", norm=norm, interpolation="nearest")
        ax.plot(1e3 * centre[0], 1e3 * centre[1], "k+", ms=10)
        ax.set(aspect="equal", title=f"spin about {axis}, $K_\\omega/K_v$ = 1", xlabel="x (mm)", ylabel="z (mm)")
    bar = fig.colorbar(image, ax=list(axes[0]), label="height of the surface (mm; initial surface at 0)")
    bar.set_ticks(np.concatenate([np.linspace(1e3 * bottom, 0, 5), np.linspace(0, 1e3 * rim, 4)[1:]]))
    bar.ax.yaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%.1f"))
    save(fig, out, "crater_top_views.png")
