#!/usr/bin/python3
"""Plots the CSV of crater-stability-map (docs/stability.md).

  stability_map.py MAP.csv --map MAP.png --collapse COLLAPSE.png

MAP.png: one panel per impact speed, dt/T_R against E, cells coloured by class, with the limits
of choose_time_step (warn, refuse), the validator's bound and the analytic Verlet limit at the
Hertz peak stiffness (omega dt = 2) drawn over them. COLLAPSE.png: the same points against the
number of steps per Hertz collision time, where the classes of all speeds fall into bands.
It also prints the figures docs/stability.md quotes.
"""
import argparse
import csv
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

CLASSES = ["stable", "inaccurate", "unstable", "too_soft"]
COLOURS = ["#4caf50", "#ffc107", "#d32f2f", "#9e9e9e"]
LABELS = ["stable", "inaccurate (ε error > 1 % or energy drift > 1e-3)",
          "unstable (blow-up)", "too soft (overlap limit at any dt)"]
# choose_time_step's limits (solver/crater/admission/time_step.hpp).
WARN_TR, REFUSE_TR = 0.2, 0.5
WARN_STEPS, REFUSE_STEPS = 25.0, 5.0  # time_step.hpp
BOUND = 0.01  # kRestitutionErrorBound


def read(path):
    rows = []
    with open(path) as f:
        for r in csv.DictReader(f):
            for k, v in r.items():
                if k not in ("class", "time_step_check", "stopped_by"):
                    r[k] = float(v)
            rows.append(r)
    return rows


def edges(centres):
    """Cell edges halfway (in log) between sorted centres."""
    c = np.log(np.asarray(centres))
    mid = 0.5 * (c[1:] + c[:-1])
    return np.exp(np.concatenate([[2 * c[0] - mid[0]], mid, [2 * c[-1] - mid[-1]]]))


def map_panel(ax, rows, speed):
    sel = [r for r in rows if r["v"] == speed]
    fs = sorted({r["dt_over_TR"] for r in sel})
    es = sorted({r["E"] for r in sel})
    grid = np.full((len(es), len(fs)), np.nan)
    for r in sel:
        grid[es.index(r["E"]), fs.index(r["dt_over_TR"])] = CLASSES.index(r["class"])
    ax.pcolormesh(edges(fs), edges(es), grid, cmap=ListedColormap(COLOURS), vmin=-0.5, vmax=3.5)
    # Along a row T_H/T_R and dt_c/T_R are fixed; take them from the row's first point.
    first = {}
    for r in sel:
        first.setdefault(r["E"], r)
    th_tr = np.array([first[e]["T_H"] / first[e]["T_R"] for e in es])
    crit = np.array([2 * first[e]["dt_over_TR"] / first[e]["omega_dt"] for e in es])
    ax.plot(np.minimum(WARN_TR, th_tr / WARN_STEPS), es, "k--", lw=1.6)
    ax.plot(np.minimum(REFUSE_TR, th_tr / REFUSE_STEPS), es, "k-", lw=2.0)
    ax.plot(crit, es, color="#1a237e", ls=":", lw=2.2)
    ax.axvline(1.0, color="#37474f", lw=1.0, ls="-.")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(edges(fs)[0], edges(fs)[-1])
    ax.set_ylim(edges(es)[0], edges(es)[-1])
    ax.set_title(f"impact speed v = {speed:g} m/s")
    ax.set_xlabel("time step dt / T_R  (T_R: Rayleigh time of the grain)")
    ax.set_ylabel("grain Young's modulus E (Pa)")


def plot_map(rows, path):
    speeds = sorted({r["v"] for r in rows})
    ncol = 2 if len(speeds) > 1 else 1
    nrow = math.ceil(len(speeds) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(6.2 * ncol, 4.6 * nrow + 1.2), squeeze=False)
    for ax, v in zip(axes.flat, speeds):
        map_panel(ax, rows, v)
    for ax in list(axes.flat)[len(speeds):]:
        ax.set_visible(False)
    handles = [Patch(color=c, label=lab) for c, lab in zip(COLOURS, LABELS)]
    handles += [
        plt.Line2D([], [], color="k", ls="--", lw=1.6,
                   label="choose_time_step warns right of this (0.2 T_R or 25 steps/collision)"),
        plt.Line2D([], [], color="k", ls="-", lw=2.0,
                   label=f"choose_time_step refuses right of this (0.5 T_R or {REFUSE_STEPS:g} steps/collision)"),
        plt.Line2D([], [], color="#1a237e", ls=":", lw=2.2,
                   label="analytic Verlet limit ω·dt = 2 at the Hertz peak stiffness"),
        plt.Line2D([], [], color="#37474f", ls="-.", lw=1.0,
                   label="scene validation: dt < T_R"),
    ]
    fig.legend(handles=handles, loc="lower center", ncol=2, fontsize=9, frameon=False)
    fig.suptitle("crater stability map: sand grains (ν = 0.3, ρ = 2600 kg/m³, ε = 0.6) in "
                 "head-on collisions, against the steel projectile, and in an elastic pack",
                 fontsize=11)
    fig.tight_layout(rect=(0, 0.11, 1, 0.97))
    fig.savefig(path, dpi=110)


def plot_collapse(rows, path):
    valid = [r for r in rows if r["class"] != "too_soft"]
    speeds = sorted({r["v"] for r in valid})
    markers = dict(zip(speeds, "o^sD"))
    fig, (a, b) = plt.subplots(1, 2, figsize=(13, 5.6))
    for v in speeds:
        sel = [r for r in valid if r["v"] == v and math.isfinite(r["restitution_error"])]
        a.scatter([r["steps_per_collision"] for r in sel],
                  [max(r["restitution_error"], 1e-5) for r in sel],
                  marker=markers[v], s=14, alpha=0.6, label=f"v = {v:g} m/s")
        for k, cls in enumerate(CLASSES[:3]):
            pts = [r for r in valid if r["v"] == v and r["class"] == cls]
            b.scatter([r["steps_per_collision"] for r in pts], [r["E"] for r in pts],
                      marker=markers[v], s=16, color=COLOURS[k], edgecolors="k", linewidths=0.2)
    for ax in (a, b):
        ax.axvline(REFUSE_STEPS, color="k", lw=2.0)
        ax.axvline(WARN_STEPS, color="k", ls="--", lw=1.6)
        ax.axvline(4.03 / 2.0, color="#1a237e", ls=":", lw=2.2)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("steps per collision T_H / dt  (T_H: Hertz time at v, stiffer contact)")
    a.axhline(BOUND, color="#d32f2f", lw=1.2)
    a.text(120, BOUND * 1.15, "1 % bound", color="#d32f2f")
    a.set_ylabel("restitution error |ε_measured − ε| / ε  (worse of the two collisions)")
    a.set_ylim(1e-4, 30)
    a.legend(loc="upper right", fontsize=9, title="impact speed (too soft left out)")
    a.set_title("restitution error falls as 1 / steps, whatever E and v")
    b.set_ylabel("grain Young's modulus E (Pa)")
    b.set_title("classes of all speeds (markers as left) fall into bands of T_H / dt")
    b.legend(handles=[Patch(color=c, label=lab) for c, lab in zip(COLOURS[:3], CLASSES[:3])]
             + [plt.Line2D([], [], color="k", lw=2.0, label=f"refuse: {REFUSE_STEPS:g} steps"),
                plt.Line2D([], [], color="k", ls="--", lw=1.6, label="warn: 25 steps"),
                plt.Line2D([], [], color="#1a237e", ls=":", lw=2.2, label="ω·dt = 2")],
             loc="upper center", bbox_to_anchor=(0.5, -0.13), fontsize=8, ncol=6, frameon=False)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def summary(rows):
    """The numbers docs/stability.md quotes."""
    valid = [r for r in rows if r["class"] != "too_soft"]
    print(f"points: {len(rows)}; too soft: {len(rows) - len(valid)}")
    for cls in CLASSES[:3]:
        s = [r["steps_per_collision"] for r in valid if r["class"] == cls]
        f = [r["dt_over_TR"] for r in valid if r["class"] == cls]
        if s:
            print(f"{cls:10s}: steps/collision {min(s):7.2f} .. {max(s):7.2f}; "
                  f"dt/T_R {min(f):.3g} .. {max(f):.3g}")
    ok = [r["omega_dt"] for r in valid if r["class"] != "unstable"]
    bad = [r["omega_dt"] for r in valid if r["class"] == "unstable"]
    print(f"omega*dt: largest not unstable {max(ok):.3f}, smallest unstable {min(bad):.3f}")
    for check in ("accept", "warn", "refuse"):
        counts = {c: sum(1 for r in rows if r["time_step_check"] == check and r["class"] == c)
                  for c in CLASSES}
        print(f"choose_time_step {check:6s}: {counts}")
    worst = max((r for r in valid if r["time_step_check"] == "accept"),
                key=lambda r: r["restitution_error"], default=None)
    if worst:
        print(f"accepted without warning, worst restitution error {worst['restitution_error']:.4f} "
              f"at E = {worst['E']:g}, v = {worst['v']:g}, dt/T_R = {worst['dt_over_TR']:.3g}, "
              f"{worst['steps_per_collision']:.1f} steps")
    undetected = [r for r in valid if r["class"] == "unstable" and r["stopped_by"] == "none"]
    print(f"unstable points the engine did not stop: {len(undetected)}"
          + "".join(f"\n  E = {r['E']:g}, v = {r['v']:g}, omega*dt = {r['omega_dt']:.3f}, "
                    f"check = {r['time_step_check']}" for r in undetected))
    drift = [r for r in valid if r["class"] == "inaccurate" and r["restitution_error"] <= BOUND]
    print(f"inaccurate by the energy drift alone: {len(drift)}")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("csv")
    p.add_argument("--map", required=True)
    p.add_argument("--collapse", required=True)
    a = p.parse_args()
    rows = read(a.csv)
    plot_map(rows, a.map)
    plot_collapse(rows, a.collapse)
    summary(rows)
    print(f"wrote {a.map} and {a.collapse}")


if __name__ == "__main__":
    main()
