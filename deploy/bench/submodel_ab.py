#!/usr/bin/python3
"""Contact sub-models A/B (issue 14): each choice of contact_law against the default, on the
same prepared beds (a paired design: every variant strikes the very bed the default strikes, so
bed-to-bed differences cancel in the paired difference).

Replicas are impacts at --points (x offsets in mm, projectile.impact_point) on beds of --seeds:
several points on one bed are how error bars are usually made (far cheaper than new beds).
The beds are settled with the default law; a variant first relaxes the bed with
its own law for bed.relax_time (crater-solve does this whenever a bed was prepared with another
law, releasing the rolling springs when their kind differs), then the projectile strikes.

With --settle, every variant (the default included) also settles beds of its own, from which
the settled φ per law is read (bed.json). These beds need no impact, and φ is a bulk property,
so they are settled in a narrower container (--settle-diameter, grain counts scaled by the
area so the bed keeps its height): a quarter of the grains at 60 mm, which makes --settle-seeds
beds per law affordable. Their φ is paired by seed like the impacts.

Observables: δ, D_c, D_0, t_90, a_y,peak, V_y 2.5 ms after touch, the rebound, and (with
--settle) φ. For each variant and observable: the mean paired change, its standard error over
the seeds, and their ratio z (|z| > 2.6 is significant at 95 % for 6 seeds: Student's t, 5 dof).

Runs are resumable: a run directory with summary.json (or failed.txt) is not run again.

Writes --docs/submodel_ab.csv (one row per variant and observable) and prints a Markdown table.

usage: deploy/bench/submodel_ab.py [--scene deploy/scenes/paper_3x.json] [--seeds 1 2]
                                   [--points 0 12 -12] [--jobs 2] [--variants NAME ...] [--settle]
                                   [--out out/submodel_ab] [--docs docs/model]
"""
import argparse
import concurrent.futures
import csv
import json
import math
import pathlib
import statistics
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from model_error import solve  # noqa: E402  (one way of running crater-solve for both benches)

DEFAULT = {"rolling": "epsd2", "tangential": "liggghts"}
VARIANTS = {
    "default": {},
    "rolling-epsd": {"rolling": "epsd"},  # Ai et al.'s k_r, incremental, dashpot off (the paper)
    "rolling-epsd3": {"rolling": "epsd3", "rolling_viscous_damping": 0.3},  # k_s 2.25: epsd + dashpot
    "rolling-angle-spring": {"rolling": "angle_spring"},
    "rolling-none": {"rolling": "none"},
    "tangential-lammps": {"tangential": "lammps"},
    "crater-0.5": {"rolling": "angle_spring", "tangential": "lammps"},  # the law before issue 14
    # Not a contact law: the time step at 0.25 instead of the scene's 0.09 T_R (issue 17 asks
    # whether a coarser step is within noise at the scene's speeds).
    "dt-0.25": {"numerics.rayleigh_fraction": 0.25},
}
VELOCITY_PROBE_S = 2.5e-3  # V_y this long after touch (the comparison with another code)
# (label, how to read it from a run, scale to the printed unit)
OBSERVABLES = [("delta_mm", "penetration_depth_m", 1e3), ("D_c_mm", "crater_diameter_m", 1e3),
               ("D_0_mm", "crater_diameter_zero_m", 1e3), ("t_90_ms", "stopping_time_90_s", 1e3),
               ("a_peak_g", "peak_acceleration_g", 1.0), ("V_y_2.5ms_m_s", "v_probe", 1.0),
               ("rebound_mm", "rebound_m", 1e3), ("phi", "packing_fraction", 1.0)]


def law(name):
    """The variant's contact_law: the default with the variant's plain (dot-free) keys."""
    return dict(DEFAULT, **{k: v for k, v in VARIANTS[name].items() if "." not in k})


def set_path(spec, dotted, value):
    *parents, leaf = dotted.split(".")
    for key in parents:
        spec = spec.setdefault(key, {})
    spec[leaf] = value


def variant_spec(base, seed, name, point_mm=0.0):
    spec = json.loads(json.dumps(base))
    spec["bed"]["seed"] = seed
    spec["contact_law"] = law(name)
    for path, value in VARIANTS[name].items():
        if "." in path:  # a scene field other than the contact law
            set_path(spec, path, value)
    if point_mm:
        spec["projectile"]["impact_point"] = {"x": point_mm * 1e-3, "z": 0.0}
    return spec


def settle_spec(base, seed, name, diameter):
    """A variant's bed for φ alone: the scene in a container of `diameter`, counts scaled by area."""
    spec = variant_spec(base, seed, name)
    area_ratio = (diameter / spec["container"]["diameter"]) ** 2
    spec["container"]["diameter"] = diameter
    for bin_ in spec["size_distribution"]:
        bin_["count"] = max(1, round(int(bin_["count"]) * area_ratio))
    return spec


def settle_bed(out, name, seed):
    return out / "settle" / f"{name}-seed{seed}"


def replicas(args):
    """(seed, point in mm, run directory name) of every replica."""
    return [(s, p, f"seed{s}-x{p:+g}mm") for s in args.seeds for p in args.points]


def velocity_after_touch(result_h5, delay):
    import h5py
    with h5py.File(result_h5, "r") as f:
        element = f["observables/projectile/velocity"]
        t = np.asarray(element["time"][()], dtype=float)
        v = np.asarray(element["value"][()], dtype=float)[:, 1]
    return float(np.interp(delay, t, v))


def read_run(run_dir):
    summary = json.loads((run_dir / "summary.json").read_text())
    summary["v_probe"] = velocity_after_touch(run_dir / "result.h5", VELOCITY_PROBE_S)
    return summary


def run_all(args, solver, base):
    out = pathlib.Path(args.out)
    pool = concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs)
    beds = [pool.submit(solve, solver, variant_spec(base, seed, "default"), out / f"bed-default-seed{seed}",
                        None, True)
            for seed in args.seeds if not (out / f"bed-default-seed{seed}" / "bed.h5").exists()]
    for f in beds:
        f.result()
    print(f"beds ready in {out}", flush=True)
    tasks = {}
    for seed, point, label in replicas(args):  # replica by replica, so a cut run has whole pairs
        for name in args.variants:
            run_dir = out / name / label
            if (run_dir / "summary.json").exists() or (run_dir / "failed.txt").exists():
                continue
            bed = out / f"bed-default-seed{seed}" / "bed.h5"
            tasks[(name, label)] = pool.submit(solve, solver, variant_spec(base, seed, name, point), run_dir, bed)
    if args.settle:  # each variant settles its own (narrower) beds, for φ
        for seed in args.settle_seeds:
            for name in args.variants:
                bed_dir = settle_bed(out, name, seed)
                if not (bed_dir / "bed.json").exists():
                    tasks[(name, f"settle seed{seed}")] = pool.submit(
                        solve, solver, settle_spec(base, seed, name, args.settle_diameter), bed_dir, None, True)
    for (name, label), f in tasks.items():
        f.result()
        print(f"  {name} {label} done", flush=True)
    pool.shutdown()


def settled_phi(out, name, seeds):
    """φ of the variant's own settle beds, or None while any is missing."""
    files = [settle_bed(out, name, s) / "bed.json" for s in seeds]
    if not all(f.exists() for f in files):
        return None
    return [json.loads(f.read_text())["packing_fraction"] for f in files]


def paired_rows(args):
    out = pathlib.Path(args.out)
    labels = [label for _, _, label in replicas(args)
              if all((out / n / label / "summary.json").exists() for n in args.variants)]
    runs = {(n, r): read_run(out / n / r) for n in args.variants for r in labels}
    rows = []
    for name in args.variants:
        for label, key, scale in OBSERVABLES:
            if label == "phi":  # settled φ: each law's own settle beds (--settle), paired by seed
                mine = settled_phi(out, name, args.settle_seeds)
                ref = settled_phi(out, "default", args.settle_seeds)
                if mine is None or ref is None:
                    continue
            else:
                mine = [scale * runs[(name, r)][key] for r in labels]
                ref = [scale * runs[("default", r)][key] for r in labels]
            diff = [a - b for a, b in zip(mine, ref)]
            n = len(diff)
            se = statistics.stdev(diff) / math.sqrt(n) if n > 1 else float("nan")
            mean_ref = statistics.mean(ref)
            rows.append({"variant": name, "observable": label, "n": n,
                         "default_mean": mean_ref, "default_sd": statistics.stdev(ref) if n > 1 else 0.0,
                         "variant_mean": statistics.mean(mine), "change": statistics.mean(diff),
                         "change_se": se,
                         "change_percent": 100 * statistics.mean(diff) / abs(mean_ref) if mean_ref else float("nan"),
                         "z": statistics.mean(diff) / se if se > 0 else (0.0 if not any(diff) else float("inf"))})
    return rows


def markdown(rows, variants):
    labels = [label for label, _, _ in OBSERVABLES if any(r["observable"] == label for r in rows)]
    lines = ["| variant | " + " | ".join(labels) + " |", "|---|" + "---|" * len(labels)]
    by = {(r["variant"], r["observable"]): r for r in rows}
    ref = [by[("default", label)] for label in labels]
    lines.append("| default (mean ± sd over beds) | " +
                 " | ".join(f"{r['default_mean']:.4g} ± {r['default_sd']:.2g}" for r in ref) + " |")
    for name in variants:
        if name == "default":
            continue
        cells = []
        for label in labels:
            r = by.get((name, label))
            cells.append("—" if r is None else f"{r['change_percent']:+.1f} % (z {r['z']:+.1f})")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    root = pathlib.Path(__file__).resolve().parents[2]
    parser.add_argument("--scene", default=str(root / "deploy/scenes/paper_3x.json"))
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--points", type=float, nargs="+", default=[0.0, 12.0, -12.0],
                        help="impact points, x offset from the axis in mm")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--variants", nargs="+",
                        default=["default", "rolling-angle-spring", "rolling-none", "tangential-lammps"])
    parser.add_argument("--settle", action="store_true", help="also settle beds with every variant (φ)")
    parser.add_argument("--settle-seeds", type=int, nargs="+", default=[1, 2, 3])
    parser.add_argument("--settle-diameter", type=float, default=0.06,
                        help="container diameter of the settle beds in m (counts scaled by area)")
    parser.add_argument("--solver", default=str(root / "build/solver/crater-solve"))
    parser.add_argument("--out", default="out/submodel_ab")
    parser.add_argument("--docs", default=str(root / "docs/model"))
    parser.add_argument("--drop-height", type=float, help="override the scene's projectile.drop_height (m)")
    parser.add_argument("--report-only", action="store_true", help="tabulate finished runs only")
    args = parser.parse_args()
    if "default" not in args.variants:
        args.variants.insert(0, "default")
    base = json.loads(pathlib.Path(args.scene).read_text())
    if args.drop_height is not None:
        base["projectile"]["drop_height"] = args.drop_height
    if not args.report_only:
        run_all(args, pathlib.Path(args.solver), base)
    rows = paired_rows(args)
    docs = pathlib.Path(args.docs)
    docs.mkdir(parents=True, exist_ok=True)
    with open(docs / "submodel_ab.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    print(markdown(rows, args.variants))


if __name__ == "__main__":
    main()
