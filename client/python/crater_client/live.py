"""Live plots of a running job, redrawn as its events arrive: live_kinematics.png (a_y/g and
V_y so far) and live_temperature.png (the newest θ slice), rewritten at most every `interval`
seconds and once more at the end. Open them in an image viewer that reloads on change.

usage: python3 -m crater_client.live JOB [--server HOST:PORT] [--token TOKEN] [--out DIR]
       [--interval SECONDS]   (server and token also from CRATER_SERVER and CRATER_TOKEN, or
       ~/.config/crater/client.json, as the crater CLI finds them)
"""
import argparse
import json
import pathlib
import time

import matplotlib.pyplot as plt
import numpy as np

from .client import Client
from .plots import DEFAULT_GRAVITY, label_kinematics_axes, theta_figure


def _gravity_of(job):
    """numerics.gravity of the job's spec, else the default."""
    try:
        return float(json.loads(job.info.spec_json).get("numerics", {}).get("gravity", DEFAULT_GRAVITY))
    except (ValueError, AttributeError):
        return DEFAULT_GRAVITY


def _draw_kinematics(t, vy, ay, out, title, gravity):
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    ax1.plot(1e3 * t, ay / gravity, lw=0.8, color="tab:red")
    ax2.plot(1e3 * t, vy, lw=1.0, color="tab:blue")
    label_kinematics_axes(ax1, ax2)
    ax1.set_title(title)
    fig.tight_layout()
    fig.savefig(out / "live_kinematics.png", dpi=100)
    plt.close(fig)


def _draw_temperature(slice_data, out):
    x, y, theta = slice_data["x"], slice_data["y"], slice_data["theta"]
    half = 0.5 * slice_data["cell"]
    extent = 1e3 * np.array([x[0] - half, x[-1] + half, y[0] - half, y[-1] + half])
    fig, _, _, title = theta_figure(theta, extent, float(theta.max()))
    title.set_text(f"granular temperature, t = {1e3 * slice_data['time']:.1f} ms")
    fig.tight_layout()
    fig.savefig(out / "live_temperature.png", dpi=100)
    plt.close(fig)


def watch_and_plot(job, out, interval=2.0):
    """Follows `job` to its end, redrawing the live plots; returns the paths written."""
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t, vy, ay, newest_slice, state = [], [], [], None, ""
    last_draw, gravity = 0.0, _gravity_of(job)

    def draw():
        if t:
            _draw_kinematics(np.concatenate(t), np.concatenate(vy), np.concatenate(ay), out,
                             f"job {job.id}: {state or 'running'}", gravity)
        if newest_slice is not None:
            _draw_temperature(newest_slice, out)

    for event in job.watch():
        if event.kind == "kinematics":
            t.append(event.data["time"])
            vy.append(event.data["velocity"][:, 1])
            ay.append(event.data["acceleration"][:, 1])
        elif event.kind == "temperature":
            newest_slice = event.data
        elif event.kind == "state":
            state = event.data["state"]
        if time.monotonic() - last_draw >= interval:
            draw()
            last_draw = time.monotonic()
    draw()
    return [p for p in (out / "live_kinematics.png", out / "live_temperature.png") if p.exists()]


def main():
    # No backend is chosen (matplotlib falls back to Agg without a display; `crater plot` sets
    # MPLBACKEND=Agg): the library never overrides the caller's.
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("job")
    parser.add_argument("--server", default=None, help="else CRATER_SERVER, the config file, 127.0.0.1:50151")
    parser.add_argument("--token", default=None, help="else CRATER_TOKEN, the config file")
    parser.add_argument("--out", default=".")
    parser.add_argument("--interval", type=float, default=2.0)
    args = parser.parse_args()
    with Client(args.server, args.token) as client:
        for path in watch_and_plot(client.job(args.job), args.out, args.interval):
            print(path)


if __name__ == "__main__":
    main()
