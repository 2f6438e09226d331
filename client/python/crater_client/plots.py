"""Plots of impact results (the pictures the paper shows). Each plot_* function takes a result
as a path or an open h5py file, draws into the axes it is given (ax=..., e.g. in a notebook) or
into a new figure, returns the Figure, and writes a PNG only when given `out`; the command line
writes them all:
  kinematics.png   a_y/g and V_y against t (t = 0 at first touch), several runs overlaid
  temperature.png  granular temperature θ on the vertical slice through the projectile axis
  crater.png       surface height change seen from above, and its azimuthal profile with D_c, D_0
  temperature.gif  a movie of the θ slices over the impact

usage: python3 -m crater_client.plots RESULT.h5 [MORE.h5 ...] [--out DIR] [--no-movie]
       [--times 2,10,20]   (θ slices at these times in ms; default: spread over the penetration)
(the first result is drawn in full; the others are overlaid on its kinematics)
"""
import argparse
import contextlib
import json
import os
import pathlib

import h5py
import matplotlib.colors
import matplotlib.pyplot as plt
import numpy as np

# No backend is chosen anywhere in the package (that would break Jupyter's inline one).
DEFAULT_GRAVITY = 9.81  # m/s², the spec's default numerics.gravity


def gravity_of(f):
    """numerics.gravity of the run's spec (stored in /parameters/spec_json), else the default."""
    try:
        text = f["parameters/spec_json"][()]
        spec = json.loads(text.decode() if isinstance(text, bytes) else text)
        return float(spec.get("numerics", {}).get("gravity", DEFAULT_GRAVITY))
    except (KeyError, ValueError, AttributeError):
        return DEFAULT_GRAVITY


def _figure(ax, nrows=1, ncols=1, **kwargs):
    """The given axes' figure and axes, or a new figure with nrows x ncols axes."""
    if ax is not None:
        if isinstance(ax, (list, tuple, np.ndarray)):
            axes = list(np.ravel(ax))
            return axes[0].figure, axes
        return ax.figure, ax
    fig, axes = plt.subplots(nrows, ncols, **kwargs)
    return fig, axes


@contextlib.contextmanager
def _opened(result):
    """An h5py file for a result given as a path (opened here and closed after) or as an open
    h5py file (used as it is)."""
    if isinstance(result, (str, os.PathLike)):
        with h5py.File(result, "r") as f:
            yield f
    else:
        yield result


def _each_opened(results):
    """_opened for one result or a list of them: a context giving the list of open files."""
    if isinstance(results, (str, os.PathLike, h5py.File)):
        results = [results]
    stack = contextlib.ExitStack()
    return stack, [stack.enter_context(_opened(r)) for r in results]


def _save(fig, out, name, **kwargs):
    if out is not None:
        fig.savefig(pathlib.Path(out) / name, **kwargs)


# Result files written before the summary took the proto's field names (summary.json's).
LEGACY_SUMMARY_NAMES = {
    "impact_speed": "impact_speed_m_s", "penetration_depth": "penetration_depth_m",
    "max_depth": "max_depth_m", "crater_diameter": "crater_diameter_m",
    "crater_diameter_zero": "crater_diameter_zero_m", "stopping_time": "stopping_time_s",
    "stopping_time_90": "stopping_time_90_s", "rest_time": "rest_time_s", "rebound": "rebound_m",
    "revolution_angle": "revolution_angle_rad",
    "revolution_angle_total": "revolution_angle_total_rad", "time_step": "time_step_s",
    "simulated_time": "simulated_time_s",
}


def summary_of(f):
    """/observables/summary as a dict with summary.json's names (crater.v1.RunSummary's), also
    for files written with the older names; ModelUsed's fields under "model"."""
    def value(dataset):
        v = dataset[()]
        return v.decode() if isinstance(v, bytes) else v
    group = f["observables/summary"]
    summary = {}
    for key in group:
        if key == "model":
            summary["model"] = {k: value(group["model"][k]) for k in group["model"]}
        else:
            summary[LEGACY_SUMMARY_NAMES.get(key, key)] = value(group[key])
    return summary


def label_kinematics_axes(ax1, ax2):
    """Zero lines and labels of the a_y/g (top) and V_y (bottom) panels."""
    for ax in (ax1, ax2):
        ax.axhline(0, color="0.6", lw=0.5)
    ax1.set_ylabel(r"$a_y / g$")
    ax2.set_ylabel(r"$V_y$ (m/s)")
    ax2.set_xlabel("t (ms)")


def theta_figure(theta, extent_mm, vmax):
    """One θ slice as a heat map with its colour bar: (fig, ax, image, title)."""
    norm = matplotlib.colors.PowerNorm(gamma=0.5, vmin=0, vmax=vmax or 1.0)  # shows weak agitation
    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    image = ax.imshow(theta, origin="lower", extent=extent_mm, cmap="inferno", norm=norm)
    fig.colorbar(image, ax=ax, label=r"$\theta$ (m$^2$/s$^2$)")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    return fig, ax, image, ax.set_title("")


def plot_kinematics(results, out=None, labels=None, ax=None):
    """a_y/g and V_y against t for one or several results (paths or h5py files), overlaid. ax: a
    pair of axes (a_y/g, V_y) to draw into. Writes kinematics.png into `out` when given."""
    stack, files = _each_opened(results)
    with stack:
        return _plot_kinematics(files, out, labels, ax)


def _plot_kinematics(files, out, labels, ax):
    fig, (ax1, ax2) = _figure(ax, 2, 1, figsize=(7, 6), sharex=True)
    for k, f in enumerate(files):
        t = f["observables/projectile/velocity/time"][:]
        v = f["observables/projectile/velocity/value"][:]
        a = f["observables/projectile/acceleration/value"][:]
        s = summary_of(f)
        label = labels[k] if labels else (f"$V_p$ = {s['impact_speed_m_s']:.2f} m/s, "
                                          f"$\\delta$ = {1e3 * s['penetration_depth_m']:.1f} mm, "
                                          f"$t_c$ = {1e3 * s['stopping_time_s']:.1f} ms")
        line, = ax1.plot(1e3 * t, a[:, 1] / gravity_of(f), lw=0.8, label=label)
        ax2.plot(1e3 * t, v[:, 1], lw=1.0, color=line.get_color())
        ax2.axvline(1e3 * s["stopping_time_s"], color=line.get_color(), ls="--", lw=0.8)
    label_kinematics_axes(ax1, ax2)
    ax1.set_title("projectile deceleration and velocity (dashed: $t_c$)")
    ax1.legend(fontsize=8)
    if ax is None:
        fig.tight_layout()
    _save(fig, out, "kinematics.png", dpi=120)
    return fig


def plot_temperature(result, out=None, frames=4, times_ms=None, ax=None):
    """θ slices of a result (a path or an h5py file): at the frames nearest `times_ms` (ms after
    touch), or `frames` spread over the penetration. ax: a list of axes, one per slice. Writes
    temperature.png into `out` when given."""
    with _opened(result) as f:
        return _plot_temperature(f, out, frames, times_ms, ax)


def _plot_temperature(f, out, frames, times_ms, ax):
    g = f["observables/granular_temperature_slice"]
    theta, times = g["value"], g["time"][:]
    origin, cell = g.attrs["origin"], float(g.attrs["cell_size"])
    ny, nx = theta.shape[1], theta.shape[2]
    extent = 1e3 * np.array([origin[0], origin[0] + nx * cell, origin[1], origin[1] + ny * cell])
    # Frames spread over the penetration (first touch to t_c), where the bed is agitated.
    t_c = float(summary_of(f)["stopping_time_s"])
    last = max(1, int(np.searchsorted(times, t_c)))
    if times_ms:
        picks = np.unique([int(np.argmin(np.abs(1e3 * times - t))) for t in times_ms])
    elif len(times) > 1:
        picks = np.unique(np.linspace(1, min(last, len(times) - 1), frames).astype(int))
    else:
        picks = [0]
    vmax = max(float(np.max(theta[k])) for k in picks) or 1.0
    norm = matplotlib.colors.PowerNorm(gamma=0.5, vmin=0, vmax=vmax)  # shows the weaker late agitation
    if ax is None:
        fig, axes = plt.subplots(1, len(picks), figsize=(3.2 * len(picks) + 1, 3.4), squeeze=False)
        axes = list(axes[0])
    else:
        axes = list(ax) if isinstance(ax, (list, tuple, np.ndarray)) else [ax]
        fig, picks = axes[0].figure, picks[:len(axes)]
    for a, k in zip(axes, picks):
        im = a.imshow(theta[k], origin="lower", extent=extent, cmap="inferno", norm=norm)
        a.set_title(f"t = {1e3 * times[k]:.1f} ms")
        a.set_xlabel("x (mm)")
    axes[0].set_ylabel("y (mm)")
    fig.colorbar(im, ax=axes, label=r"$\theta$ (m$^2$/s$^2$)")
    _save(fig, out, "temperature.png", dpi=120, bbox_inches="tight")
    return fig


def plot_crater(result, out=None, ax=None):
    """The surface height change of a result (a path or an h5py file) from above and its
    azimuthal profile with D_c and D_0. ax: a pair of axes (map, profile). Writes crater.png into
    `out` when given."""
    with _opened(result) as f:
        return _plot_crater(f, out, ax)


def _plot_crater(f, out, ax):
    hm = f["observables/height_map"]
    change = hm["final"][:] - hm["initial"][:]
    origin, cell = hm.attrs["origin"], float(hm.attrs["cell_size"])
    nz, nx = change.shape
    extent = 1e3 * np.array([origin[0], origin[0] + nx * cell, origin[1], origin[1] + nz * cell])
    r = f["observables/crater_profile/radius"][:]
    dh = f["observables/crater_profile/height_change"][:]
    s = summary_of(f)
    fig, (ax1, ax2) = _figure(ax, 1, 2, figsize=(11, 4.2))
    lim = np.nanmax(np.abs(change)) or 1.0
    im = ax1.imshow(1e3 * change, origin="lower", extent=extent, cmap="RdBu_r",
                    vmin=-1e3 * lim, vmax=1e3 * lim)
    ax1.set_xlabel("x (mm)")
    ax1.set_ylabel("z (mm)")
    ax1.set_title("surface height change (top view)")
    fig.colorbar(im, ax=ax1, label="height change (mm)")
    ax2.plot(1e3 * r, 1e3 * dh, "o-", ms=3)
    ax2.axhline(0, color="0.6", lw=0.5)
    ax2.axvline(0.5e3 * s["crater_diameter_m"], color="tab:red", ls="--",
                label=f"$D_c/2$ (rim), $D_c$ = {1e3 * s['crater_diameter_m']:.1f} mm")
    ax2.axvline(0.5e3 * s["crater_diameter_zero_m"], color="tab:green", ls=":",
                label=f"$D_0/2$, $D_0$ = {1e3 * s['crater_diameter_zero_m']:.1f} mm")
    ax2.set_xlabel("distance from the projectile axis (mm)")
    ax2.set_ylabel("azimuthal mean height change (mm)")
    ax2.legend(fontsize=8)
    if ax is None:
        fig.tight_layout()
    _save(fig, out, "crater.png", dpi=120)
    return fig


def temperature_movie(f, out, fps=8):
    """temperature.gif: every θ slice of the run, one frame each, on a common colour scale."""
    from matplotlib.animation import FuncAnimation, PillowWriter
    g = f["observables/granular_temperature_slice"]
    theta, times = g["value"][:], g["time"][:]
    origin, cell = g.attrs["origin"], float(g.attrs["cell_size"])
    ny, nx = theta.shape[1], theta.shape[2]
    extent = 1e3 * np.array([origin[0], origin[0] + nx * cell, origin[1], origin[1] + ny * cell])
    fig, _, image, title = theta_figure(theta[0], extent, float(theta.max()))

    def frame(k):
        image.set_data(theta[k])
        title.set_text(f"granular temperature, t = {1e3 * times[k]:.1f} ms")
        return image, title

    FuncAnimation(fig, frame, frames=len(times), blit=False).save(out / "temperature.gif", writer=PillowWriter(fps=fps))
    plt.close(fig)


def plot_results(results, out, movie=True, times_ms=None):
    """Writes the plots of the first result (kinematics overlaid for all) into `out`;
    returns the paths written."""
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    files = [h5py.File(r, "r") for r in results]
    try:
        for fig in (plot_kinematics(files, out), plot_temperature(files[0], out, times_ms=times_ms),
                    plot_crater(files[0], out)):
            plt.close(fig)
        names = ["kinematics.png", "temperature.png", "crater.png"]
        if movie:
            temperature_movie(files[0], out)
            names.append("temperature.gif")
    finally:
        for f in files:
            f.close()
    return [out / n for n in names]


def main():
    # No backend is chosen here either (matplotlib falls back to Agg without a display, and
    # `crater plot` sets MPLBACKEND=Agg): the library never overrides the caller's.
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("results", nargs="+")
    parser.add_argument("--out", default=None)
    parser.add_argument("--no-movie", action="store_true")
    parser.add_argument("--times", default="", help="θ slices at these times (ms), e.g. 2,10,20")
    args = parser.parse_args()
    out = args.out or pathlib.Path(args.results[0]).parent
    times_ms = [float(t) for t in args.times.split(",") if t.strip()]
    paths = plot_results(args.results, out, movie=not args.no_movie, times_ms=times_ms or None)
    print(json.dumps({"plots": [str(p) for p in paths]}))


if __name__ == "__main__":
    main()
