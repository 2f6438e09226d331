#!/usr/bin/python3
"""Bed-to-bed spread of the impact observables: the same scene on beds prepared with different
random seeds (the noise floor against which rank counts, time steps or reduced models are
judged), and optionally the same bed on several rank counts.

usage: deploy/bench/bed_spread.py SCENE.json [--seeds 7 8 9 10 11] [--ranks 1 2 4] [--out DIR]
"""
import argparse
import json
import os
import pathlib
import statistics
import subprocess

KEYS = [("penetration_depth_m", "delta (mm)", 1e3), ("crater_diameter_m", "D_c (mm)", 1e3),
        ("crater_diameter_zero_m", "D_0 (mm)", 1e3), ("stopping_time_s", "t_c (ms)", 1e3),
        ("stopping_time_90_s", "t_90 (ms)", 1e3), ("peak_acceleration_g", "a_peak (g)", 1.0),
        ("packing_fraction", "phi", 1.0)]


def solve(root, spec, out, ranks=1, bed=None):
    cmd = [str(root / "build/solver/crater-solve"), "--spec", str(spec), "--out", str(out)]
    if bed:
        cmd += ["--bed", str(bed)]
    if ranks > 1:
        cmd = ["mpirun", "-n", str(ranks)] + cmd
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_rmaps_base_oversubscribe="1")
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, env=env)
    return json.loads((out / "summary.json").read_text())


def table(title, rows):
    print(title)
    print("  " + " | ".join(["run"] + [label for _, label, _ in KEYS]))
    for name, s in rows:
        print("  " + " | ".join([name] + [f"{scale * s[key]:.4g}" for key, _, scale in KEYS]))
    if len(rows) > 1:
        for stat in ("mean", "stdev"):
            f = getattr(statistics, stat)
            print("  " + " | ".join([stat] + [f"{f([scale * s[key] for _, s in rows]):.3g}"
                                              for key, _, scale in KEYS]))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("spec")
    p.add_argument("--seeds", type=int, nargs="+", default=[7, 8, 9, 10, 11])
    p.add_argument("--ranks", type=int, nargs="*", default=[])
    p.add_argument("--out", default="out/spread")
    a = p.parse_args()
    root = pathlib.Path(__file__).resolve().parents[2]
    out = pathlib.Path(a.out)
    base = json.loads(pathlib.Path(a.spec).read_text())
    seeds = []
    for seed in a.seeds:
        spec = dict(base, bed=dict(base["bed"], seed=seed))
        path = out / f"seed{seed}.json"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(spec))
        seeds.append((f"seed {seed}", solve(root, path, out / f"seed{seed}")))
    table(f"bed-to-bed spread of {a.spec} ({len(seeds)} beds, 1 rank):", seeds)
    if a.ranks:
        first = out / f"seed{a.seeds[0]}"
        runs = [(f"{k} rank(s)", solve(root, out / f"seed{a.seeds[0]}.json", out / f"ranks{k}", k,
                                       first / "bed.h5")) for k in a.ranks]
        table(f"the bed of seed {a.seeds[0]} on {a.ranks} ranks:", runs)


if __name__ == "__main__":
    main()
