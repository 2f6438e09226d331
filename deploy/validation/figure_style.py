"""The one look of the reproduction's figures: point means with their 95 % intervals over beds,
one colour per packing fraction in every figure, and how a figure is written."""
import math

import matplotlib.pyplot as plt
import matplotlib.ticker

# One colour per φ, keyed by the packing's rank (loosest first) among the height study's
# packings, so that a φ has the same colour in every figure (issue 26: green was one φ in one
# figure and another φ in the next).
PHI_PALETTE = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple"]
_PACKINGS = []  # settling frictions, loosest bed (highest friction) first
ERROR_BARS = "Error bars: 95 % intervals over beds (t·se, replicas of a bed averaged first)"


def register_packings(settling_frictions):
    """Fixes the colour of each packing for the whole report (loosest first)."""
    _PACKINGS[:] = sorted({float(m) for m in settling_frictions}, reverse=True)


def packing_colour(settling_friction):
    """The colour of the packing settled at `settling_friction` (grey if it is not one of the
    height study's packings)."""
    m = float(settling_friction)
    for rank, known in enumerate(_PACKINGS):
        if math.isclose(m, known, rel_tol=1e-9, abs_tol=1e-12):
            return PHI_PALETTE[rank % len(PHI_PALETTE)]
    return "0.4"


def errorbar(ax, x, stats, y, label=None, y_scale=1.0, color=None, **kwargs):
    """Means of observable `y` (point_stats columns <y>_mean, <y>_ci) against `x`, ± the 95 %
    interval over beds; returns matplotlib's ErrorbarContainer (.lines[0]: the line of means)."""
    style = dict(marker="o", ms=4, capsize=3, lw=1)
    style.update(kwargs)
    err = y_scale * stats[f"{y}_ci"]
    if not err.notna().any():  # one bed, or nothing measured: matplotlib cannot take all-NaN errors
        err = None
    return ax.errorbar(x, y_scale * stats[f"{y}_mean"], yerr=err, label=label, color=color, **style)


def log_ticks(ax, axis="both"):
    """Plain-number ticks (1, 2, 3, 5 × 10^k) on log axes instead of matplotlib's 10^k only."""
    for which in (["x", "y"] if axis == "both" else [axis]):
        target = ax.xaxis if which == "x" else ax.yaxis
        target.set_major_locator(matplotlib.ticker.LogLocator(base=10, subs=(1.0, 2.0, 3.0, 5.0)))
        target.set_major_formatter(matplotlib.ticker.FuncFormatter(lambda v, _: f"{v:g}"))
        target.set_minor_formatter(matplotlib.ticker.NullFormatter())


def save(fig, out, name, dpi=130):
    if not fig.get_constrained_layout():  # a figure laid out by constraints (a shared colour bar) keeps it
        fig.tight_layout()
    fig.savefig(out / name, dpi=dpi)
    plt.close(fig)
