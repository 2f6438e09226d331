"""The grain-size ladder's section of the report (issue 30): each observable against d̄/D_p at
the rungs k = 4, 3, 2, 1.5 and 1 (k = 1: the paper's Table I grains, d̄ = 1 mm, D_p/d̄ = 15), per
packing and drop height, with its 95 % interval over beds, and its extrapolation to the paper's
d̄/D_p from the rungs coarser than the paper's (checked against the k = 1 runs it did not use).

The rung of a run is read from its grain count (Table I / k³, less the few trimmed), the packing
from the rung's settling friction: the higher of a rung's two frictions gives its loosest beds
(φ = 0.554), the lower its densest (0.632), whatever values a rung's calibration chose.
"""
import math

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from figure_style import ERROR_BARS, errorbar, save
from report_text import pm
from validation_data import HEIGHT, SETTLING_FRICTION, point_stats

PAPER_GRAINS = 941715  # Table I
PAPER_MEAN_DIAMETER = 1.0e-3  # m, Table I's count-weighted mean
LADDER_HEIGHTS = (0.01, 0.1, 1.0)
OBSERVABLES = {"penetration_depth_m": ("δ", "mm", 1e3), "crater_diameter_bounded_m": ("D_c", "mm", 1e3),
               "stopping_time_90_s": ("t_90", "ms", 1e3), "peak_acceleration_g": ("a_y,peak", "g", 1.0),
               "packing_fraction": ("φ", "", 1.0)}


def grain_scale(grains):
    """k of a bed with `grains` grains: (Table I / grains)^(1/3), to the nearest half (a trimmed
    bed has ≈ 1.6 % fewer grains than inserted, well inside the rounding)."""
    return round(2.0 * (PAPER_GRAINS / float(grains)) ** (1.0 / 3.0)) / 2.0


def has_rungs(runs):
    """Whether `runs` span two rungs or more (each run with its grain count and projectile)."""
    needed = {"grains", "projectile_diameter_m", SETTLING_FRICTION, HEIGHT}
    if len(runs) == 0 or not needed <= set(runs.columns) or runs["grains"].isna().any():
        return False
    return runs["grains"].map(grain_scale).nunique() > 1


def with_rungs(runs, projectile_diameter):
    """`runs` with k, d̄/D_p and the packing ("loose" or "dense") of each run."""
    out = runs.copy()
    out["k"] = [grain_scale(g) for g in out["grains"]]
    out["d_over_Dp"] = out["k"] * PAPER_MEAN_DIAMETER / projectile_diameter
    loose_friction = out.groupby("k")[SETTLING_FRICTION].transform("max")
    out["packing"] = np.where(out[SETTLING_FRICTION] == loose_friction, "loose", "dense")
    return out


def linear_extrapolation(x, y, se, x0):
    """(value, standard error) at x0 of the straight line fitted to (x, y); needs two distinct x.
    With every point's se given (> 0) the weights are 1/se² and the value's se is the fit's own
    (not rescaled by the scatter: two rungs leave no degrees of freedom); otherwise the points
    weigh the same and the se comes from the residuals (NaN with no degree of freedom left)."""
    x, y, se = (np.asarray(v, dtype=float) for v in (x, y, se))
    keep = ~np.isnan(y)
    x, y, se = x[keep], y[keep], se[keep]
    if len(np.unique(x)) < 2:
        return math.nan, math.nan
    weighted = bool(np.all(se > 0))  # False for NaN too
    w = 1.0 / se**2 if weighted else np.ones_like(x)
    design = np.vstack([np.ones_like(x), x - x0]).T
    cov = np.linalg.inv(design.T @ (design * w[:, None]))
    coef = cov @ (design.T @ (w * y))
    if not weighted:
        dof = len(x) - 2
        residual = y - design @ coef
        cov = cov * (float(residual @ residual) / dof if dof > 0 else math.nan)
    return float(coef[0]), float(math.sqrt(cov[0, 0]))


def rung_points(runs):
    """point_stats per (packing, h, k) of the ladder's observables."""
    columns = [c for c in OBSERVABLES if c in runs]
    return point_stats(runs, ["packing", HEIGHT, "k"], columns)


def extrapolations(points, paper_x, used=lambda k: k > 1):
    """Per (packing, h, observable): the rungs' line evaluated at the paper's d̄/D_p, from the
    rungs `used` selects, beside the k = 1 measurement where there is one."""
    rows = []
    for (packing, h), group in points.groupby(["packing", HEIGHT]):
        fit = group[[used(k) for k in group["k"]]]
        k1 = group[group["k"] == 1]
        for column in OBSERVABLES:
            if f"{column}_mean" not in group:
                continue
            value, se = linear_extrapolation(fit["k"] * paper_x, fit[f"{column}_mean"], fit[f"{column}_se"], paper_x)
            rows.append({"packing": packing, HEIGHT: h, "observable": column, "rungs": len(fit),
                         "extrapolated": value, "extrapolated_se": se,
                         "k1_mean": float(k1[f"{column}_mean"].iloc[0]) if len(k1) else math.nan,
                         "k1_ci": float(k1[f"{column}_ci"].iloc[0]) if len(k1) else math.nan})
    return pd.DataFrame(rows)


def ladder_figure(points, paper_x, figures):
    """One panel per observable: its rung means ± 95 % against d̄/D_p, a line per (packing, h)."""
    columns = [c for c in OBSERVABLES if f"{c}_mean" in points]
    fig, axes = plt.subplots(1, len(columns), figsize=(3.2 * len(columns), 3.2))
    for ax, column in zip(np.atleast_1d(axes), columns):
        name, unit, scale = OBSERVABLES[column]
        for (packing, h), group in points.groupby(["packing", HEIGHT]):
            group = group.sort_values("k")
            errorbar(ax, group["k"] * paper_x, group, column, label=f"{packing}, h = {h:g} m", y_scale=scale,
                     ls="-" if packing == "loose" else "--")
        ax.axvline(paper_x, color="0.6", lw=0.8)
        ax.set_xlabel("d̄ / D_p")
        ax.set_ylabel(f"{name} ({unit})" if unit else name)
        ax.set_xlim(left=0)
    np.atleast_1d(axes)[0].legend(fontsize=6)
    save(fig, figures, "ladder.png")


def scale_section(report, runs, projectile_diameter):
    """The "Scale" section: the ladder's figure, its point table and the extrapolations."""
    paper_x = PAPER_MEAN_DIAMETER / projectile_diameter
    runs = with_rungs(runs[runs[HEIGHT].isin(LADDER_HEIGHTS)], projectile_diameter)
    points = rung_points(runs)
    ladder_figure(points, paper_x, report.figures)
    table = extrapolations(points, paper_x)
    rungs = ", ".join(f"k = {k:g}: {n} run{'' if n == 1 else 's'}" for k, n in runs.groupby("k").size().sort_index(ascending=False).items())
    lines, waiting = [], set()
    for _, r in table.iterrows():
        name, unit, scale = OBSERVABLES[r["observable"]]
        if r["rungs"] < 2 and math.isnan(r["k1_mean"]):  # nothing to extrapolate or compare yet
            waiting.add(f"{r['packing']} h = {r[HEIGHT]:g} m")
            continue
        k1 = f"{pm(scale * r['k1_mean'], scale * r['k1_ci'])} {unit}" if not math.isnan(r["k1_mean"]) else "not run"
        lines.append(f"| {r['packing']} | {r[HEIGHT]:g} | {name} | {r['rungs']} | "
                     f"{pm(scale * r['extrapolated'], 1.96 * scale * r['extrapolated_se'])} {unit} | {k1} |")
    report.section("Scale: the grain-size ladder to the paper's grains", "ladder.png",
                   f"Rungs: {rungs}. d̄/D_p = {paper_x:.3f} is the paper's (k = 1, grey line). {ERROR_BARS}. "
                   "The extrapolation is a straight line in d̄/D_p through the rungs coarser than the paper's "
                   "(weights 1/se²; ± 1.96 × the fit's se), to be read against the k = 1 runs, which it does not use.\n\n"
                   "| packing | h (m) | observable | rungs fitted | extrapolated to k = 1 | measured at k = 1 |\n"
                   "|---|---|---|---|---|---|\n" + "\n".join(lines)
                   + ("\n\nOne rung so far, nothing extrapolated: " + ", ".join(sorted(waiting)) + "." if waiting else ""))
    report.table("ladder_points", points)
    report.table("ladder_extrapolation", table)
