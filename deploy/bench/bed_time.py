#!/usr/bin/python3
"""Where bed preparation's time goes, and what a faster preparation costs in the bed.

Prepares the beds of one scene with several variants of its `bed` settings (and the same seeds
for every variant, so that the comparison is paired), one `crater-solve --bed-only` at a time,
alternating the variants seed by seed so that all see the same machine load. For each bed it
prints the simulated time and the steps of each phase (deterministic), the solver's CPU and wall
seconds (from the child's rusage: on a shared machine CPU seconds are the figure to compare),
φ and the number of grains. With --impact it then strikes every bed with the scene's projectile
(the same impact for every variant) and adds δ, D_c and t_c. The last table gives each variant
against the first, paired by seed: the mean difference and its standard error over seeds, next
to the bed-to-bed spread (sd over seeds) of the first variant. Each finished bed is saved to
--out/bed_time.json at once; a rerun with the same --out skips what is there (resumable).

With --lammps, each seed's insertion (crater-insert: the very grains and positions crater starts
from) is also settled by LAMMPS (Debian's `lmp`, in.pour of deploy/bench/bed_to_lammps.py: the
same contact law, settling friction, time step and calm criterion), on the same number of ranks,
after crater's beds of that seed: its time is LAMMPS' time-to-bed for the same grains (settle
only: crater's time also includes its relaxations and the trim).

usage: bed_time.py --spec SCENE.json --seeds 1 2 [--variant NAME=JSON ...] [--impact]
                   [--lammps | --lammps-only | --reparse] [--ranks N] [--out DIR] [--build DIR]
  --variant soft='{"bed": {"settling_stiffness_scale": 0.1}}'   (JSON merged into the scene)
  The first variant is the reference; "default" (the scene as it is) is always first.
"""
import argparse
import copy
import json
import math
import os
import pathlib
import re
import resource
import shutil
import subprocess
import sys
import time

import h5py
import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
SOLVER = ROOT / "build" / "solver" / "crater-solve"
INSERT = ROOT / "build" / "solver" / "crater-insert"
PROGRESS = re.compile(r"^\[(\w+) *\] step +(\d+) +t = +([0-9.eE+-]+) s +wall +([0-9.]+) s")


def merged(base, extra):
    out = copy.deepcopy(base)
    for key, value in extra.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merged(out[key], value)
        else:
            out[key] = value
    return out


def run_solver(arguments, ranks, log, program=None, cwd=None):
    """Runs crater-solve (or `program`); returns (CPU seconds of its processes, wall seconds)."""
    program = program or SOLVER
    command = [str(program)] + arguments
    if ranks > 1:
        command = ["mpirun", "-np", str(ranks)] + command
    environment = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
                       OMP_NUM_THREADS="1")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.monotonic()
    with open(log, "w") as out:
        done = subprocess.run(command, stdout=out, stderr=subprocess.STDOUT, env=environment,
                              cwd=cwd)
    wall = time.monotonic() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        sys.exit(f"bed_time: {' '.join(command)} failed; its output is in {log}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return cpu, wall


def phases(log):
    """[(phase, first step, simulated t, wall s)] in order: one entry per phase change."""
    out = []
    for line in pathlib.Path(log).read_text().splitlines():
        m = PROGRESS.match(line)
        if m and (not out or out[-1][0] != m.group(1)):
            out.append((m.group(1), int(m.group(2)), float(m.group(3)), float(m.group(4))))
    return out


def add_phases(row, log):
    """Where each phase starts (simulated s, step, wall s) from the solver's progress lines."""
    for phase, step, t, w in phases(log):
        row[f"{phase}_from_t_s"], row[f"{phase}_from_step"], row[f"{phase}_from_wall_s"] = t, step, w
    # The settle (fall included) ends where the first relaxation starts.
    row["settle_steps"], row["settle_end_t_s"] = row["relax_from_step"], row["relax_from_t_s"]


def bed_numbers(path):
    with h5py.File(path, "r") as f:
        return {"phi": float(f["packing_fraction"][()]), "grains": int(f["grains/id"].shape[0]),
                "settled_time_s": float(f["settled_time"][()])}


def impact_numbers(directory):
    summary = json.loads((directory / "summary.json").read_text())
    names = ("penetration_depth_m", "crater_diameter_m", "stopping_time_s", "stopping_time_90_s",
             "peak_acceleration_g")
    return {name: summary[name] for name in names}


def prepare(spec, name, seed, args, impact_spec):
    """The variant's bed of `seed`, then (--impact) the reference scene's impact on it: every bed
    is struck by the same projectile at the same time step, also when a variant changes the
    numerics of the preparation."""
    directory = args.out / f"{name}-seed{seed}"
    directory.mkdir(parents=True, exist_ok=True)
    scene = merged(spec, {"bed": {"seed": seed}})
    (directory / "scene.json").write_text(json.dumps(scene, indent=1))
    (directory / "impact_scene.json").write_text(json.dumps(merged(impact_spec, {"bed": {"seed": seed}}), indent=1))
    bed_row = directory / "bed_row.json"  # a bed finished before a stop is not prepared again
    if bed_row.exists() and (directory / "bed.h5").exists():
        row = json.loads(bed_row.read_text())
    else:
        cpu, wall = run_solver(["--spec", str(directory / "scene.json"), "--out", str(directory),
                                "--bed-only"], args.ranks, directory / "bed.log")
        row = {"variant": name, "seed": seed, "cpu_s": cpu, "wall_s": wall}
        row.update(bed_numbers(directory / "bed.h5"))
        add_phases(row, directory / "bed.log")
        bed_row.write_text(json.dumps(row))
    if args.impact:
        impact_dir = directory / "impact"
        impact_dir.mkdir(exist_ok=True)
        cpu, wall = run_solver(["--spec", str(directory / "impact_scene.json"), "--out", str(impact_dir),
                                "--bed", str(directory / "bed.h5")], args.ranks,
                               impact_dir / "impact.log")
        row.update(impact_numbers(impact_dir))
        row["impact_cpu_s"] = cpu
    return row


def lammps_pour(spec, seed, args):
    """LAMMPS settling crater's insertion of `seed` (the default variant's bed of the same seed
    sets the rolling stiffness, as for the settling comparison)."""
    directory = args.out / f"lammps-seed{seed}"
    directory.mkdir(parents=True, exist_ok=True)
    scene_file = args.out / f"default-seed{seed}" / "scene.json"
    subprocess.run([str(INSERT), "--spec", str(scene_file), "--out", str(directory / "insertion.h5")],
                   check=True, stdout=subprocess.DEVNULL)
    subprocess.run([sys.executable, str(ROOT / "deploy" / "bench" / "bed_to_lammps.py"), "convert",
                    "--bed", str(directory / "insertion.h5"), "--spec", str(scene_file),
                    "--out", str(directory), "--pour", "--contacts-from",
                    str(args.out / f"default-seed{seed}" / "bed.h5")],
                   check=True, stdout=subprocess.DEVNULL)
    lmp = shutil.which("lmp") or sys.exit("bed_time: --lammps needs Debian's lammps (lmp)")
    cpu, wall = run_solver(["-in", "in.pour", "-log", "pour.log", "-screen", "none", "-echo", "none"],
                           args.ranks, directory / "lmp.out", program=lmp, cwd=directory)
    calm = re.search(r"pour: calm after (\d+) steps, t = ([0-9.eE+-]+) s",
                     (directory / "pour.log").read_text())
    return {"variant": "lammps", "seed": seed, "cpu_s": cpu, "wall_s": wall,
            "settle_steps": int(calm.group(1)), "settle_end_t_s": float(calm.group(2))}


def paired_table(rows, names, seeds):
    keys = ["cpu_s", "wall_s", "settle_steps", "settle_end_t_s", "phi", "grains", "settled_time_s",
            "penetration_depth_m",
            "crater_diameter_m", "stopping_time_90_s", "peak_acceleration_g", "impact_cpu_s"]
    by = {(r["variant"], r["seed"]): r for r in rows}
    reference = names[0]
    print(f"\npaired against {reference} over seeds {seeds}: mean difference ± se (relative), "
          f"and {reference}'s sd over seeds")
    for key in keys:
        if key not in by[(reference, seeds[0])]:
            continue
        ref = np.array([by[(reference, s)][key] for s in seeds], dtype=float)
        spread = np.std(ref, ddof=1) if len(seeds) > 1 else math.nan
        line = f"  {key:22s} {reference} {ref.mean():.6g} (sd {spread:.3g})"
        for name in names[1:]:
            if key not in by[(name, seeds[0])]:
                continue
            other = np.array([by[(name, s)][key] for s in seeds], dtype=float)
            d = other - ref
            se = np.std(d, ddof=1) / math.sqrt(len(d)) if len(d) > 1 else math.nan
            line += f" | {name} {d.mean():+.4g} ± {se:.2g} ({100 * d.mean() / ref.mean():+.1f} %)"
        print(line)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--spec", required=True, type=pathlib.Path)
    parser.add_argument("--seeds", nargs="+", type=int, default=[1, 2])
    parser.add_argument("--variant", action="append", default=[], metavar="NAME=JSON")
    parser.add_argument("--impact", action="store_true")
    parser.add_argument("--lammps", action="store_true")
    parser.add_argument("--lammps-only", action="store_true",
                        help="only LAMMPS' settle, added to an earlier run's bed_time.json in --out")
    parser.add_argument("--ranks", type=int, default=1)
    parser.add_argument("--reparse", action="store_true",
                        help="no runs: read --out's bed_time.json and logs again and print the tables")
    parser.add_argument("--out", type=pathlib.Path, default=ROOT / "out" / "bed_time")
    parser.add_argument("--build", type=pathlib.Path, default=ROOT / "build",
                        help="the build tree whose crater-solve and crater-insert run (default: build/)")
    args = parser.parse_args()
    global SOLVER, INSERT
    SOLVER, INSERT = args.build / "solver" / "crater-solve", args.build / "solver" / "crater-insert"
    spec = json.loads(args.spec.read_text())
    variants = {"default": spec}
    for item in args.variant:
        name, _, text = item.partition("=")
        try:
            variants[name] = merged(spec, json.loads(text))
        except json.JSONDecodeError as e:
            sys.exit(f"bed_time: --variant {name}: not JSON ({e})")
    print(f"machine: {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}; scene {args.spec.name}; "
          f"{args.ranks} rank(s); seeds {args.seeds}")
    if args.reparse:
        rows = json.loads((args.out / "bed_time.json").read_text())
        for row in rows:
            if row["variant"] != "lammps":
                add_phases(row, args.out / f"{row['variant']}-seed{row['seed']}" / "bed.log")
        paired_table(rows, list(dict.fromkeys(r["variant"] for r in rows)), args.seeds)
        return
    if args.lammps_only:
        rows = [r for r in json.loads((args.out / "bed_time.json").read_text()) if r["variant"] != "lammps"]
        for seed in args.seeds:
            rows.append(lammps_pour(spec, seed, args))
            print(json.dumps(rows[-1]), flush=True)
        (args.out / "bed_time.json").write_text(json.dumps(rows, indent=1))
        paired_table(rows, list(dict.fromkeys(r["variant"] for r in rows)), args.seeds)
        return
    # Resumable: each finished bed (and impact) is saved at once and not run again.
    saved = args.out / "bed_time.json"
    rows = json.loads(saved.read_text()) if saved.exists() else []
    done = {(r["variant"], r["seed"]) for r in rows}
    for seed in args.seeds:
        jobs = list(variants.items()) + ([("lammps", None)] if args.lammps else [])
        for name, scene in jobs:
            if (name, seed) in done:
                continue
            row = lammps_pour(spec, seed, args) if name == "lammps" else prepare(scene, name, seed, args, spec)
            rows.append(row)
            print(json.dumps(row), flush=True)
            args.out.mkdir(parents=True, exist_ok=True)
            saved.write_text(json.dumps(rows, indent=1))
    paired_table(rows, list(variants) + (["lammps"] if args.lammps else []), args.seeds)


if __name__ == "__main__":
    main()
