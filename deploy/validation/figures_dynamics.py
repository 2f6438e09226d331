"""The paper's results 3-6: the projectile's deceleration (a_y(t), its peak against V_p², the
inertial part against Katsuragi's drag), the stopping time against t_o, V_y(t) and the rebound,
and the granular temperature below and above the projectile before the rebound."""
import dataclasses
import math

import h5py
import matplotlib.pyplot as plt
import numpy as np

from crater_client import fits, scaling
from crater_client.plots import plot_temperature
from figure_style import errorbar, save
from validation_data import GRAIN_DENSITY, GRAVITY, HEIGHT, PROJECTILE_DENSITY, SETTLING_FRICTION, \
    by_packing, first_replica, loosest, packing_label, point_stats, read_series

# The paper's Katsuragi constants (its figure 7c): κ = 37.6287 kg/s², d₁ = 0.0189 m.
PAPER_KAPPA, PAPER_D1 = 37.6287, 0.0189


def series_by_height(collected, runs):
    """{h: Series} of the loosest beds' first replica, one curve per drop height."""
    found = {}
    for _, row in first_replica(loosest(runs)).sort_values(HEIGHT).iterrows():
        path = collected.result(row["job_id"])
        if path is not None:
            found[row[HEIGHT]] = read_series(path)
    return found


def deceleration(curves, runs, out):
    """Result 3: a_y/g against t for several h; a_y,peak against V_p² by φ. Returns the slope of
    a_y,peak/g against V_p² per φ (least squares over the point means) and its error."""
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    for h, s in curves.items():
        ax1.plot(1e3 * s.t, s.a / GRAVITY, lw=0.7, label=f"h = {h:g} m")
    ax1.set(xlabel="t (ms)", ylabel="$a_y/g$", title=f"loosest beds ({packing_label(runs, runs[SETTLING_FRICTION].max())})")
    ax1.legend(fontsize=8)
    slopes = {}
    for label, group in by_packing(runs):
        stats = point_stats(group, [HEIGHT], ["impact_speed_m_s", "peak_acceleration_g"])
        v2 = stats["impact_speed_m_s_mean"] ** 2
        errorbar(ax2, v2, stats, "peak_acceleration_g", label)
        if len(stats) > 2:
            (slope, _), cov = np.polyfit(v2, stats["peak_acceleration_g_mean"], 1, cov=True)
            slopes[label] = (slope, math.sqrt(cov[0, 0]))
    ax2.set(xlabel="$V_p^2$ (m²/s²)", ylabel="$a_{y,peak}/g$")
    ax2.legend(fontsize=8)
    save(fig, out, "deceleration.png")
    return slopes


def inertial_drag(curves, m_p, out):
    """Result 4: a_y,inertial = a_y + g − (κ/m_p) y against V² during penetration (the paper's
    κ), with Katsuragi's V²/d₁; and ξ, κ fitted to our a_y(y, V) (covariance errors)."""
    fig, ax = plt.subplots(figsize=(6, 4.2))
    samples = []
    for h, s in curves.items():
        moving = (s.t > 0) & (s.v < 0) & (s.t < s.summary["stopping_time_s"])
        inertial = scaling.inertial_acceleration(s.a[moving], s.depth[moving], PAPER_KAPPA, m_p, GRAVITY)
        ax.plot(s.v[moving] ** 2, inertial, ".", ms=1.5, alpha=0.5, label=f"h = {h:g} m")
        samples.append((s.a[moving], s.depth[moving], s.v[moving], np.full(moving.sum(), h)))
    v2 = np.linspace(0, max((v ** 2).max() for _, _, v, _ in samples), 20) if samples else np.zeros(1)
    ax.plot(v2, scaling.katsuragi_inertial_acceleration(PAPER_D1, np.sqrt(v2)), "k--", label="Katsuragi et al. ($d_1$ = 0.0189 m)")
    ax.set(xlabel="$V^2$ (m²/s²)", ylabel="$a_{y,inertial}$ (m/s²)")
    ax.legend(fontsize=8, markerscale=5)
    save(fig, out, "inertial_drag.png")
    if not samples:
        return None
    a, y, v, run = (np.concatenate(parts) for parts in zip(*samples))
    return fits.fit_katsuragi_drag(a, y, -v, mass=m_p, g=GRAVITY, runs=run)


# The paper's result 5 holds for V_p ≥ 0.99 m/s (here h ≥ 0.05 m).
FAST_IMPACT = 0.99


@dataclasses.dataclass
class StoppingTimes:
    """t_c of one packing over its impacts at V_p ≥ FAST_IMPACT: mean, standard error, runs, and
    the mean of each drop height (s)."""
    label: str
    mean: float
    se: float
    runs: int
    by_height: list


def stopping_time(runs, d_p, out):
    """Result 5: t_c against V_p by φ with Goldman & Umbanhowar's t_o; the spread of t_c over
    V_p ≥ 0.99 m/s (the paper: nearly independent of V_p, close to t_o). Returns t_o and a
    StoppingTimes per packing."""
    t_o = scaling.goldman_umbanhowar_time(PROJECTILE_DENSITY, GRAIN_DENSITY, d_p, GRAVITY)
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for label, group in by_packing(runs):
        stats = point_stats(group, [HEIGHT], ["impact_speed_m_s", "stopping_time_s", "stopping_time_90_s"])
        errorbar(ax, stats["impact_speed_m_s_mean"], stats, "stopping_time_s", f"$t_c$, {label}", 1e3)
        ax.plot(stats["impact_speed_m_s_mean"], 1e3 * stats["stopping_time_90_s_mean"], "x:", lw=0.8,
                label=f"$t_{{90}}$, {label}")
    ax.axhline(1e3 * t_o, color="k", ls="--", lw=1, label=f"$t_o$ = {1e3 * t_o:.1f} ms")
    ax.set(xlabel="$V_p$ (m/s)", ylabel="time (ms)")
    ax.legend(fontsize=7)
    save(fig, out, "stopping_time.png")
    fast = runs[runs["impact_speed_m_s"] >= FAST_IMPACT]
    per_packing = [StoppingTimes(label, group["stopping_time_s"].mean(),
                                 group["stopping_time_s"].std(ddof=1) / math.sqrt(len(group)), len(group),
                                 list(group.groupby(HEIGHT)["stopping_time_s"].mean()))
                   for label, group in by_packing(fast)]
    return t_o, per_packing


def velocity_and_rebound(curves, runs, out):
    """Results 5-6: V_y(t) with the rebound zoomed, and Δy_rebound against H by φ."""
    fig, (ax1, ax2, ax3) = plt.subplots(1, 3, figsize=(15, 4.2))
    for h, s in curves.items():
        ax1.plot(1e3 * s.t, s.v, lw=0.8, label=f"h = {h:g} m")
        late = s.t > 0.6 * s.summary["stopping_time_s"]
        ax2.plot(1e3 * s.t[late], s.v[late], lw=0.8)
    ax2.axhline(0, color="k", lw=0.5)
    ax2.set_ylim(-0.05, 0.05)
    ax1.set(xlabel="t (ms)", ylabel="$V_y$ (m/s)")
    ax2.set(xlabel="t (ms)", ylabel="$V_y$ (m/s), zoomed on the stop")
    ax1.legend(fontsize=8)
    d_p = runs["projectile_diameter_m"].iloc[0]
    for label, group in by_packing(runs):
        stats = point_stats(group, [HEIGHT], ["H_m", "rebound_m"])
        errorbar(ax3, stats["H_m_mean"], stats, "rebound_m", label, 1 / d_p)
    ax3.set(xscale="log", xlabel="H (m)", ylabel="$Δy_{rebound}/D_p$")
    ax3.legend(fontsize=8)
    save(fig, out, "velocity_rebound.png")


# A slice cell's θ = |u'|²/3 about its own mean velocity: a cell with one or two grains in it
# reads ~0 whatever they do, so such cells count as empty.
MIN_GRAINS_PER_CELL = 3


def temperature_below_behind(path, series, d_p, impact_x=0.0):
    """Mean θ per frame in front of (below) and behind (above) the projectile: (t, θ_below,
    θ_behind). Below: the cells within one D_p under its bottom and D_p/2 of its axis. Behind:
    the cells above its centre and within 1.5 D_p of its axis, i.e. the crater's walls and any
    grains over the projectile (the crater stays open: the cells straight above it are empty in
    our runs). The paper (θ snapshots at φ = 0.554, h = 1 m): θ reaches zero below it earlier
    than above it."""
    rows = []
    with h5py.File(path, "r") as f:
        g = f["observables/granular_temperature_slice"]
        theta, times, grains = g["value"][:], g["time"][:], g["grain_count"][:]
        origin, cell = g.attrs["origin"], float(g.attrs["cell_size"])
    ny, nx = theta.shape[1:]
    x = origin[0] + (np.arange(nx) + 0.5) * cell
    y = origin[1] + (np.arange(ny) + 0.5) * cell
    radius = 0.5 * d_p
    for k, t in enumerate(times):
        y_centre = radius - np.interp(t, series.t, series.depth)
        filled = grains[k] >= MIN_GRAINS_PER_CELL
        below = ((y < y_centre - radius) & (y > y_centre - radius - d_p))[:, None] & \
            (np.abs(x - impact_x) < radius)[None, :] & filled
        behind = (y > y_centre)[:, None] & (np.abs(x - impact_x) < 3.0 * radius)[None, :] & filled
        if below.any() and behind.any():
            rows.append((t, theta[k][below].mean(), theta[k][behind].mean()))
    return np.array(rows)


def temperature(path, series, d_p, out):
    """Result 6: θ slices through the axis before the rebound (h = 1 m run of the loosest beds)
    and θ below against behind the projectile over time."""
    t_c = series.summary["stopping_time_s"]
    with h5py.File(path, "r") as f:
        fig = plot_temperature(f, times_ms=[1e3 * t_c * q for q in (0.1, 0.4, 0.7, 0.95)])
        fig.savefig(out / "temperature_slices.png", dpi=120, bbox_inches="tight")
        plt.close(fig)
    rows = temperature_below_behind(path, series, d_p)
    fig, ax = plt.subplots(figsize=(6, 3.8))
    if len(rows):
        ax.semilogy(1e3 * rows[:, 0], rows[:, 1], "o-", ms=3, label="below the projectile (within $D_p$)")
        ax.semilogy(1e3 * rows[:, 0], rows[:, 2], "s-", ms=3, label="behind it (above its centre, within $1.5 D_p$ of its axis)")
    ax.axvline(1e3 * t_c, color="k", ls="--", lw=0.8, label="$t_c$")
    ax.set(xlabel="t (ms)", ylabel=r"mean $\theta$ (m²/s²)")
    ax.legend(fontsize=8)
    save(fig, out, "temperature_below_above.png")
    late = rows[(rows[:, 0] > 0.6 * t_c) & (rows[:, 0] < t_c)] if len(rows) else rows
    return late
