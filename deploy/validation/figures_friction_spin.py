"""The paper's results 7 and 8: the four friction cases, and the projectile's spin."""
import math

import h5py
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from crater_client import fits
from figure_style import errorbar, save
from validation_data import GRAVITY, HEIGHT, first_replica, point_stats, read_series

FRICTION = "friction"  # the case axis of deploy/studies/validation_friction.json
SPIN = "spin"          # the case axis of deploy/studies/validation_spin.json
ALL_ON, ALL_OFF = "mu != 0 (all on)", "mu = 0 (all off, rolling too)"
OBSERVABLES = ["penetration_depth_m", "crater_diameter_m", "stopping_time_s", "stopping_time_90_s", "rebound_m", "H_m"]
# Without friction the projectile creeps on (~1 cm/s after 0.1 s) and never reaches V_y = 0, so
# t_c is the stop rule's max_time; the cases are compared by t_90 (90 % of the final depth).
FRICTION_TIMES = "stopping_time_90_s"


def ratio(stats_off, stats_on, name):
    """mean_off / mean_on and its standard error (first-order propagation of both se)."""
    a, b = stats_off[f"{name}_mean"], stats_on[f"{name}_mean"]
    if a == 0.0:  # e.g. no crater rim found without friction
        return 0.0, math.nan
    se = abs(a / b) * math.hypot(stats_off[f"{name}_se"] / a, stats_on[f"{name}_se"] / b)
    return a / b, se


def friction_cases(collected, runs, out):
    """Result 7: δ, D_c, t_c and t_90, and the rebound against h per case; a_y(t) and V_y(t)
    with and without friction at h = 0.1 m. Returns (ratios per h, fit of b for μ = 0, rebound
    at μ = 0)."""
    stats = point_stats(runs, [HEIGHT, FRICTION], OBSERVABLES)
    fig, axes = plt.subplots(2, 3, figsize=(15, 8.4))
    by_h = [("penetration_depth_m", "δ (mm)"), ("crater_diameter_m", "$D_c$ (mm)"),
            ("stopping_time_s", "$t_c$ (ms; dotted: $t_{90}$)"), ("rebound_m", r"$Δy_{rebound}$ (mm)")]
    panels = [axes[0, 0], axes[0, 1], axes[0, 2], axes[1, 2]]
    for case, group in stats.groupby(FRICTION, sort=False):
        drawn = [errorbar(ax, group[HEIGHT], group, name, case, 1e3) for ax, (name, _) in zip(panels, by_h)]
        panels[2].plot(group[HEIGHT], 1e3 * group[f"{FRICTION_TIMES}_mean"], "x:", lw=0.8,
                       color=drawn[2].lines[0].get_color())
    for ax, (_, label) in zip(panels, by_h):
        ax.set(xscale="log", xlabel="h (m)", ylabel=label)
    for case in (ALL_ON, ALL_OFF):
        row = first_replica(runs[(runs[FRICTION] == case) & (runs[HEIGHT] == 0.1)])
        path = collected.result(row["job_id"].iloc[0]) if len(row) else None
        if path is not None:
            s = read_series(path)
            axes[1, 0].plot(1e3 * s.t, s.a / GRAVITY, lw=0.7, label=case)
            axes[1, 1].plot(1e3 * s.t, s.v, lw=0.8, label=case)
    axes[1, 0].set(xlabel="t (ms)", ylabel="$a_y/g$ (h = 0.1 m)")
    axes[1, 1].set(xlabel="t (ms)", ylabel="$V_y$ (m/s, h = 0.1 m)")
    for ax in axes.flat:
        ax.legend(fontsize=7)
    save(fig, out, "friction_cases.png")
    ratios = {}
    for h, group in stats.groupby(HEIGHT):
        on, off = group[group[FRICTION] == ALL_ON], group[group[FRICTION] == ALL_OFF]
        if len(on) and len(off):
            ratios[h] = {name: ratio(off.iloc[0], on.iloc[0], name)
                         for name in ("penetration_depth_m", "crater_diameter_m", FRICTION_TIMES)}
    off = runs[runs[FRICTION] == ALL_OFF]
    found = off[off["crater_diameter_m"] > 0]  # D_c = 0: no rim found, nothing to fit
    fit = fits.fit_power_law(found["H_m"], found["crater_diameter_m"], groups=found[HEIGHT]) \
        if found[HEIGHT].nunique() > 1 else None
    rebound = (off["rebound_m"].mean(), off["rebound_m"].std(ddof=1) / math.sqrt(len(off))) if len(off) > 1 else None
    return ratios, fit, rebound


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


def spin(collected, runs, out):
    """Result 8: D_c, δ, α_y and the rebound against K_w/K_v (about y); δ about x, y, z at
    K_w/K_v = 1. Returns the point statistics."""
    runs = runs.assign(alpha_y_deg=[revolution_y_degrees(collected, j) for j in runs["job_id"]])
    about_y = point_stats(runs[runs["axis"] == "y"], ["ratio"], OBSERVABLES + ["alpha_y_deg"])
    fig, axes = plt.subplots(1, 4, figsize=(18, 4))
    panels = [("crater_diameter_m", 1e3, "$D_c$ (mm)"), ("penetration_depth_m", 1e3, "δ (mm)"),
              ("alpha_y_deg", 1.0, r"$\alpha_y$ (°)"), ("rebound_m", 1e3, r"$Δy_{rebound}$ (mm)")]
    for ax, (name, scale, label) in zip(axes, panels):
        errorbar(ax, 100 * about_y["ratio"], about_y, name, y_scale=scale)
        ax.set(xlabel=r"$K_\omega/K_v$ (%), spin about y", ylabel=label)
    save(fig, out, "spin.png")
    by_axis = point_stats(runs[runs["ratio"] == 1.0], ["axis"], OBSERVABLES)
    if len(by_axis):
        spin_by_axis(by_axis, out)
    else:  # part way through the study there may be no K_w/K_v = 1 runs yet: no stale figure
        (out / "spin_by_axis.png").unlink(missing_ok=True)
    return about_y, by_axis


def spin_by_axis(by_axis, out):
    """δ and D_c at K_w/K_v = 1 for spin about x, y and z (the paper: ω_x, ω_z give lower δ)."""
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.8))
    for ax, (name, label) in zip(axes, [("penetration_depth_m", "δ (mm)"), ("crater_diameter_m", "$D_c$ (mm)")]):
        ax.bar(by_axis["axis"], 1e3 * by_axis[f"{name}_mean"], yerr=1e3 * by_axis[f"{name}_se"], capsize=4,
               color="tab:blue", alpha=0.7)
        ax.set(xlabel=r"spin axis ($K_\omega/K_v$ = 1)", ylabel=label)
    save(fig, out, "spin_by_axis.png")


def top_view(ax, path, title):
    """The final bed seen from above, every grain drawn lowest first and coloured by the height of
    its top, so that what shows is the surface: the crater, its rim and the corona (the paper's
    top views). Returns the colour mapping."""
    with h5py.File(path, "r") as f:
        x = f["particles/bed/position/value"][-1]
        r = f["particles/bed/radius"][-1] if f["particles/bed/radius"].ndim > 1 else f["particles/bed/radius"][:]
        centre = f["observables/projectile/position/value"][0]
    top = x[:, 1] + r
    order = np.argsort(top)
    dots_per_m = ax.figure.dpi * ax.get_position().width * ax.figure.get_figwidth() / np.ptp(x[:, 0])
    image = ax.scatter(1e3 * x[order, 0], 1e3 * x[order, 2], s=(2 * r[order] * dots_per_m) ** 2 * 0.8,
                       c=1e3 * top[order], cmap="terrain", vmin=-25, vmax=15, linewidths=0)
    ax.plot(1e3 * centre[0], 1e3 * centre[2], "k+", ms=10)
    ax.set(aspect="equal", title=title, xlabel="x (mm)", ylabel="z (mm)")
    return image


def crater_top_views(collected, runs, out):
    """Top views of the final bed for spin about x, y and z at K_w/K_v = 1 (first replica, on
    the axis)."""
    picks = [first_replica(runs[(runs["ratio"] == 1.0) & (runs["axis"] == a)]) for a in ("x", "y", "z")]
    picks = [(a, p["job_id"].iloc[0]) for a, p in zip("xyz", picks) if len(p)]
    picks = [(a, collected.result(job)) for a, job in picks if collected.result(job) is not None]
    if not picks:
        return
    fig, axes = plt.subplots(1, len(picks), figsize=(4.5 * len(picks) + 1.2, 4.2), squeeze=False,
                             layout="constrained")
    for ax, (axis, path) in zip(axes[0], picks):
        image = top_view(ax, path, f"spin about {axis}, $K_\\omega/K_v$ = 1")
    fig.colorbar(image, ax=list(axes[0]), label="height of the grain tops (mm; surface at 0)")
    save(fig, out, "crater_top_views.png")
