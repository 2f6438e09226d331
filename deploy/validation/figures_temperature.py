"""The paper's result 6: the granular temperature θ below and behind the projectile before the
rebound, per bed, and the θ slices drawn as the paper's figure (projectile drawn, a_y/g below
with the frames' instants marked)."""
import h5py
import matplotlib.colors
import matplotlib.patches
import matplotlib.pyplot as plt
import numpy as np

from figure_style import save
from validation_data import GRAVITY, read_series

# A slice cell's θ = |u'|²/3 about its own mean velocity: a cell with one or two grains in it
# reads ~0 whatever they do, so such cells count as empty.
MIN_GRAINS_PER_CELL = 3
FRAMES = (0.1, 0.4, 0.7, 0.95)  # the slices' instants, in units of t_c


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


def late_fraction(rows, t_c):
    """The fraction of the frames of 0.6–1 t_c in which θ below < θ behind (NaN without any)."""
    late = rows[(rows[:, 0] > 0.6 * t_c) & (rows[:, 0] < t_c)] if len(rows) else rows
    return float((late[:, 1] < late[:, 2]).mean()) if len(late) else float("nan")


def slices(path, series, d_p, out, title):
    """θ slices through the axis at FRAMES × t_c with the projectile drawn where it is, and a_y/g
    below them with those instants marked. Returns the slice cell size (m)."""
    t_c = series.summary["stopping_time_s"]
    with h5py.File(path, "r") as f:
        g = f["observables/granular_temperature_slice"]
        theta, times = g["value"][:], g["time"][:]
        origin, cell = g.attrs["origin"], float(g.attrs["cell_size"])
    ny, nx = theta.shape[1:]
    extent = 1e3 * np.array([origin[0], origin[0] + nx * cell, origin[1], origin[1] + ny * cell])
    picks = [int(np.argmin(np.abs(times - q * t_c))) for q in FRAMES]
    vmax = max(float(theta[k].max()) for k in picks) or 1.0
    norm = matplotlib.colors.PowerNorm(gamma=0.5, vmin=0, vmax=vmax)  # shows the weaker late agitation
    fig = plt.figure(figsize=(14, 6.4), layout="constrained")
    grid = fig.add_gridspec(2, len(picks), height_ratios=[1.3, 1])
    axes = [fig.add_subplot(grid[0, i]) for i in range(len(picks))]
    for ax, k in zip(axes, picks):
        image = ax.imshow(theta[k], origin="lower", extent=extent, cmap="inferno", norm=norm)
        centre = 0.5 * d_p - np.interp(times[k], series.t, series.depth)
        ax.add_patch(matplotlib.patches.Circle((0.0, 1e3 * centre), 1e3 * 0.5 * d_p, fill=False, ec="cyan", lw=1.2))
        ax.set(title=f"t = {1e3 * times[k]:.1f} ms", xlabel="x (mm)")
    axes[0].set_ylabel("y (mm)")
    fig.colorbar(image, ax=axes, label=r"$\theta$ (m$^2$/s$^2$)")
    ax = fig.add_subplot(grid[1, :])
    ax.plot(1e3 * series.t, series.a / GRAVITY, "k-", lw=0.7)
    for k in picks:
        ax.axvline(1e3 * times[k], color="tab:red", ls="--", lw=0.8)
    ax.set(xlabel="t (ms)", ylabel="$a_y/g$", title=f"{title}; dashed: the slices' instants")
    save(fig, out, "temperature_slices.png")
    return cell


def temperature_per_bed(collected, top_runs, d_p, out):
    """θ below against behind the projectile for each bed's on-axis run at the top height: the
    fraction of late frames (0.6–1 t_c) with θ below < θ behind per bed, and the figures of the
    first bed. Returns ({seed: fraction}, the slices' caption or "")."""
    fractions, caption = {}, ""
    on_axis = top_runs[(top_runs["impact_x_m"].abs() < 1e-9) & (top_runs["impact_z_m"].abs() < 1e-9)]
    for seed, bed in on_axis.sort_values("seed").groupby("seed"):
        path = collected.result(bed["job_id"].iloc[0])
        if path is None:
            continue
        series = read_series(path)
        rows = temperature_below_behind(path, series, d_p)
        fractions[seed] = late_fraction(rows, series.summary["stopping_time_s"])
        if not caption:
            cell = slices(path, series, d_p, out, f"bed seed {seed}, on the axis")
            caption = (f"θ slices of bed seed {seed} struck on the axis, the projectile drawn (cyan) where it is; "
                       f"below, its a_y/g with the slices' instants. The slice cells are {1e3 * cell:g} mm, the run's "
                       "own output grid (outputs of the scene), not the paper's.")
            below_above(rows, series.summary["stopping_time_s"], out)
    return fractions, caption


def below_above(rows, t_c, out):
    fig, ax = plt.subplots(figsize=(6, 3.8))
    if len(rows):
        ax.semilogy(1e3 * rows[:, 0], rows[:, 1], "o-", ms=3, label="below the projectile (within $D_p$)")
        ax.semilogy(1e3 * rows[:, 0], rows[:, 2], "s-", ms=3, label="behind it (above its centre, within $1.5 D_p$ of its axis)")
    ax.axvline(1e3 * t_c, color="k", ls="--", lw=0.8, label="$t_c$")
    ax.set(xlabel="t (ms)", ylabel=r"mean $\theta$ (m²/s²)")
    ax.legend(fontsize=8)
    save(fig, out, "temperature_below_above.png")
