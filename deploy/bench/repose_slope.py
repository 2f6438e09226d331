"""The angle of repose of a poured pile from its grains' positions (deploy/scenes/repose.json).

Free surface: the floor is divided into square columns of side CELL mean grain diameters (the
trim's height map, docs/engine.md, at one grain instead of two, to resolve the slope); each
column's surface point is the top (y + r) of its highest grain, at that grain's own distance ρ
from the container's axis (so the point lies on the surface whatever its place in the column;
equal-area columns give every ρ the same small upward bias of taking a maximum, which does not
tilt the fit).
Foot: the pile's radius R_foot is the outer edge of the last radial bin (width CELL d̄) whose
mean surface stands more than FOOT_LAYERS d̄ above the floor; beyond it lie the grains that
rolled away on the steel floor.
Fit: least squares of the surface points against ρ in the flank window FLANK × R_foot, which
leaves out the rounded apex (ρ < ~20 mm ≈ 0.4 R_foot on repose.json's piles, R_foot ≈ 51 mm)
and the toe (the pile's last layers thin out to the floor). The slope's magnitude is μ_rep = tan(angle).
The window and bins are fixed constants, not tuned per pile.
"""
import math

import numpy as np

CELL = 1.0  # column side and radial bin width, in mean grain diameters
FOOT_LAYERS = 2.0  # the foot: where the mean surface falls to this many d̄ above the floor
FLANK = (0.45, 0.85)  # fit window, fractions of R_foot


def column_tops(x, z, top, cell):
    """The highest grain of each square column: (its ρ, its top), one row per occupied column."""
    ix, iz = np.floor(x / cell).astype(np.int64), np.floor(z / cell).astype(np.int64)
    key = (ix - ix.min()) * (iz.max() - iz.min() + 1) + (iz - iz.min())
    order = np.lexsort((-top, key))  # by column, highest first
    first = np.ones(len(order), bool)
    first[1:] = key[order][1:] != key[order][:-1]
    chosen = order[first]
    return np.hypot(x[chosen], z[chosen]), top[chosen]


def radial_profile(rho, top, width):
    """Mean surface height per radial bin: (bin centres, means, counts); empty bins are NaN."""
    edges = np.arange(0.0, rho.max() + width, width)
    index = np.digitize(rho, edges) - 1
    counts = np.bincount(index, minlength=len(edges) - 1)[: len(edges) - 1]
    sums = np.bincount(index, weights=top, minlength=len(edges) - 1)[: len(edges) - 1]
    with np.errstate(invalid="ignore", divide="ignore"):
        means = np.where(counts > 0, sums / counts, np.nan)
    return 0.5 * (edges[:-1] + edges[1:]), means, counts


def pile_foot(centres, means, width, level):
    """Outer edge of the last bin, walking out from the axis, whose mean stands above level."""
    foot = 0.0
    for c, m in zip(centres, means):
        if not (m > level):
            break
        foot = c + 0.5 * width
    return foot


def fit_line(rho, top):
    """Least-squares slope and intercept, and the slope's standard error."""
    a = np.vstack([rho, np.ones_like(rho)]).T
    (slope, intercept), residual, *_ = np.linalg.lstsq(a, top, rcond=None)
    dof = max(len(rho) - 2, 1)
    sigma2 = float(residual[0]) / dof if len(residual) else 0.0
    slope_se = math.sqrt(sigma2 / np.sum((rho - rho.mean()) ** 2))
    return float(slope), float(intercept), slope_se


def measure(position, radius, bottom=0.0):
    """μ_rep of the pile whose grains have centres position [N, 3] (y up) and radii [N] on a
    floor at y = bottom. Returns a dict with mu, angle_deg, the slope's fit error, r_foot, the
    window, the cell, the surface points and the radial profile (for the figure)."""
    position, radius = np.asarray(position, float), np.asarray(radius, float)
    d_mean = 2.0 * float(radius.mean())
    cell = CELL * d_mean
    top = position[:, 1] + radius - bottom
    rho, surface = column_tops(position[:, 0], position[:, 2], top, cell)
    centres, means, counts = radial_profile(rho, surface, cell)
    r_foot = pile_foot(centres, means, cell, FOOT_LAYERS * d_mean)
    lo, hi = FLANK[0] * r_foot, FLANK[1] * r_foot
    inside = (rho >= lo) & (rho <= hi)
    if inside.sum() < 10:
        raise ValueError(f"only {inside.sum()} surface points in the flank window "
                         f"[{lo:.4g}, {hi:.4g}] m: no pile?")
    slope, intercept, slope_se = fit_line(rho[inside], surface[inside])
    return {"mu": -slope, "mu_fit_se": slope_se, "angle_deg": math.degrees(math.atan(-slope)),
            "intercept": intercept, "r_foot": r_foot, "window": (lo, hi), "cell": cell,
            "d_mean": d_mean, "points": int(inside.sum()), "rho": rho, "surface": surface,
            "profile": (centres, means, counts)}


def tolerance(mu, cell, window):
    """How far a correct measurement may miss tan(angle): the slope change if the surface were
    misread by one column's rise (μ × cell) at one end of the window against the other."""
    return mu * cell / (window[1] - window[0])
