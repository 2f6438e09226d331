#!/usr/bin/python3
"""Angle of repose of the engine's grains: piles poured by deploy/scenes/repose.json on several
seeds (one bed each, prepared with crater-solve --bed-only, one at a time), each pile's flank
slope measured by repose_slope.py, and μ_rep = tan(angle) reported as mean ± sd (and se) over
the beds. The paper's Katsuragi constants imply μ_rep = 0.6 (PHYSICS.md).

Resumable: a seed whose bed.h5 exists is measured, not prepared again.

usage: deploy/bench/angle_of_repose.py [--seeds 1 2 3] [--out out/repose] [--docs docs/validation]
           [--scene deploy/scenes/repose.json] [--set bed.settling_stiffness_scale=1 --tag stiff]
"""
import argparse
import csv
import json
import math
import pathlib
import re
import statistics
import subprocess
import sys
import time

import h5py

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import repose_slope  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]


def seed_spec(base, seed, overrides):
    spec = json.loads(json.dumps(base))
    spec["bed"]["seed"] = seed
    for path, value in overrides:
        *sections, field = path.split(".")
        node = spec
        for s in sections:
            node = node.setdefault(s, {})
        node[field] = value
    return spec


def prepare(solver, spec, bed_dir):
    """Prepares the bed in bed_dir (bed.h5, bed.json, solve.log) unless it is there."""
    if (bed_dir / "bed.h5").exists():
        return
    bed_dir.mkdir(parents=True, exist_ok=True)
    (bed_dir / "spec.json").write_text(json.dumps(spec, indent=1))
    t0 = time.monotonic()
    with open(bed_dir / "solve.log", "w") as log:
        subprocess.run([str(solver), "--spec", str(bed_dir / "spec.json"), "--out", str(bed_dir),
                        "--bed-only"], check=True, stdout=log, stderr=subprocess.STDOUT)
    print(f"  {bed_dir.name}: prepared in {time.monotonic() - t0:.0f} s", flush=True)


def measure_bed(bed_dir):
    with h5py.File(bed_dir / "bed.h5", "r") as f:
        position, radius = f["grains/position"][()], f["grains/radius"][()]
        bottom = float(f["bottom_height"][()])
    m = repose_slope.measure(position, radius, bottom)
    log = (bed_dir / "solve.log").read_text() if (bed_dir / "solve.log").exists() else ""
    wall = re.search(r"bed prepared: .*, ([0-9.]+) s wall", log)
    m["wall_seconds"] = float(wall.group(1)) if wall else float("nan")
    m["grains"] = len(radius)
    m["warnings"] = re.findall(r"^warning: (.*)$", log, re.M)
    return m


def summary(rows):
    mus = [r["mu"] for r in rows]
    n = len(mus)
    sd = statistics.stdev(mus) if n > 1 else float("nan")
    return {"n": n, "mean": statistics.mean(mus), "sd": sd, "se": sd / math.sqrt(n)}


def figure(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    fig, ax = plt.subplots(figsize=(7, 4.2))
    first = rows[0]
    ax.plot(1e3 * first["rho"], 1e3 * first["surface"], ".", ms=2, color="0.7",
            label=f"column tops, seed {first['seed']}")
    for r in rows:
        centres, means, _ = r["profile"]
        line, = ax.plot(1e3 * centres, 1e3 * means, "-", lw=1,
                        label=f"seed {r['seed']}: μ = {r['mu']:.3f} ({r['angle_deg']:.1f}°)")
        lo, hi = r["window"]
        x = np.array([lo, hi])
        ax.plot(1e3 * x, 1e3 * (r["intercept"] - r["mu"] * x), "k--", lw=1.2)
    ax.set_xlabel("distance from the axis ρ (mm)")
    ax.set_ylabel("surface height above the floor (mm)")
    ax.set_title("poured piles (repose.json): mean column top per bin; black dashed: flank fits")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def write_csv(rows, path):
    keys = ["seed", "grains", "mu", "mu_fit_se", "angle_deg", "r_foot", "points", "wall_seconds"]
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: r[k] for k in keys})


def parse_set(text):
    path, value = text.split("=", 1)
    return path, json.loads(value)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scene", default=str(ROOT / "deploy/scenes/repose.json"))
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    p.add_argument("--set", type=parse_set, action="append", default=[], metavar="SECTION.FIELD=JSON",
                   help="override a scene field (e.g. bed.settling_stiffness_scale=1)")
    p.add_argument("--tag", default="", help="name of the variant made with --set (its beds and files)")
    p.add_argument("--solver", default=str(ROOT / "build/solver/crater-solve"))
    p.add_argument("--out", default="out/repose")
    p.add_argument("--docs", default=str(ROOT / "docs/validation"))
    a = p.parse_args()
    base = json.loads(pathlib.Path(a.scene).read_text())
    suffix = f"-{a.tag}" if a.tag else ""
    rows = []
    for seed in a.seeds:
        bed_dir = pathlib.Path(a.out) / f"seed{seed}{suffix}"
        prepare(pathlib.Path(a.solver), seed_spec(base, seed, a.set), bed_dir)
        rows.append(dict(measure_bed(bed_dir), seed=seed))
    print(f"angle of repose, {a.scene} {suffix}: flank window {repose_slope.FLANK} x R_foot, "
          f"columns and bins {repose_slope.CELL} d_mean")
    print("| seed | grains | μ_rep | fit se | angle (°) | R_foot (mm) | points | wall (s) |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['seed']} | {r['grains']} | {r['mu']:.3f} | {r['mu_fit_se']:.3f} | "
              f"{r['angle_deg']:.1f} | {1e3 * r['r_foot']:.1f} | {r['points']} | {r['wall_seconds']:.0f} |")
        for w in r["warnings"]:
            print(f"  seed {r['seed']} warning: {w}")
    s = summary(rows)
    angle = math.degrees(math.atan(s["mean"]))
    print(f"μ_rep = {s['mean']:.3f} ± {s['sd']:.3f} (sd; se {s['se']:.3f}) over {s['n']} beds, "
          f"angle {angle:.1f}°; the paper's Katsuragi constants imply 0.6")
    docs = pathlib.Path(a.docs)
    docs.mkdir(parents=True, exist_ok=True)
    write_csv(rows, docs / f"angle_of_repose{suffix}.csv")
    figure(rows, docs / f"angle_of_repose{suffix}.png")


if __name__ == "__main__":
    main()
