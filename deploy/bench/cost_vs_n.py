#!/usr/bin/python3
"""The engine's cost against the number of grains (issue 29): the ladder's beds (the paper's bed
with grains k times larger, deploy/ladder/make_scenes.py) from k = 3 (≈ 35 000 grains) to
k = 1 (≈ 940 000), each timed by deploy/bench/lammps_compare.sh (crater-bench and Debian's LAMMPS
on the same settled bed, the settling and the impact phase, 1 and 2 ranks, alternating the codes
round by round). Prints and writes, per rung and rank count: particle-steps per second per core
(fastest round) of both codes and their paired ratio (median over rounds), the share of crater's
step spent building lists, its list builds, and its memory per grain (engine state, and the
process peak). A missing bed is prepared first with `crater-solve --bed-only` on 2 ranks into the
ladder's bed cache (out/ladder/beds, shared with the ladder's own runs).

  deploy/bench/cost_vs_n.py [--rungs 3 2 1.5 1] [--packing 554] [--rounds 2] [--work 1e8]
                            [--bed K=BED.h5 ...] [--csv docs/performance/cost_vs_n.csv] [--plot PNG]
--work is particle-steps per phase and round (steps = work / grains, at least 100): the same
work at every N, so every phase takes about the same time. --bed K=BED.h5 times rung K on a
given bed of its grains instead (e.g. one settled soft, for speed only: the throughput needs a
settled bed of the rung's grains, not the ladder's recipe). Machine load matters: pause other
heavy work while this runs (the figures are comparable within one run only).
"""
import argparse
import csv
import os
import pathlib
import re
import statistics
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
SOLVER = ROOT / "build" / "solver" / "crater-solve"
BED_CACHE = ROOT / "out" / "ladder" / "beds"
MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1", "OMP_NUM_THREADS": "1"}


def scene_path(k, packing):
    return ROOT / "deploy" / "scenes" / f"paper_k{k:g}_phi{packing}.json"


def bed_for(scene, log):
    """The scene's prepared bed in the ladder's cache (prepared on 2 ranks when missing)."""
    before = set(BED_CACHE.glob("*.h5")) if BED_CACHE.exists() else set()
    out = ROOT / "out" / "ladder" / f"bed-{scene.stem}"
    cmd = ["mpirun", "--oversubscribe", "-np", "2", str(SOLVER), "--spec", str(scene),
           "--out", str(out), "--bed-only", "--bed-cache", str(BED_CACHE)]
    with open(log, "a") as f:
        subprocess.run(cmd, check=True, stdout=f, stderr=subprocess.STDOUT,
                       env={**os.environ, **MPI_ENV})
    text = log.read_text()
    found = re.findall(r"reusing the prepared bed (\S+)", text) + re.findall(
        r"the bed is already prepared: (\S+)", text)
    if found:
        return pathlib.Path(found[-1])
    new = sorted(set(BED_CACHE.glob("*.h5")) - before)
    if len(new) != 1:
        sys.exit(f"cost_vs_n: cannot tell which bed {scene.name} made (see {log})")
    return new[0]


def number(pattern, text):
    m = re.search(pattern, text, re.M)
    return float(m.group(1)) if m else float("nan")


def crater_phase(text, phase):
    """Figures of one crater-bench log for 'settling' or 'impact'."""
    split = re.search(rf"^{phase} per step, last round.*: (.*)$", text, re.M).group(1)
    parts = {name: float(us) for name, us in re.findall(r"(\w+) ([0-9.]+) \[", split)}
    total = sum(parts.values())
    return {"seconds": number(rf"^{phase} phase: +([0-9.]+) s", text),
            "speed": number(rf"^{phase} phase: .* ([0-9.e+]+) particle-steps/s/core", text),
            "builds": number(rf"^{phase} phase: .*\((\d+) list builds\)", text),
            "list_share": parts.get("lists", 0.0) / total if total else float("nan"),
            "bytes": number(rf"^{phase} memory: engine state ([0-9.]+) bytes", text)}


def lammps_seconds(path):
    return number(r"^Loop time of ([0-9.e+-]+) on", path.read_text()) if path.exists() else float("nan")


def time_rung(k, packing, args, logs):
    scene = scene_path(k, packing)
    log = logs / f"k{k:g}.log"
    log.write_text("")
    bed = args.beds.get(f"{k:g}") or bed_for(scene, log)
    grains = int(re.search(r"(\d+) grains", subprocess.run(
        [str(ROOT / "build" / "solver" / "crater-bench"), "--spec", str(scene), "--bed", str(bed),
         "--steps", "1", "--repeat", "1", "--phase", "settle"], check=True, capture_output=True,
        text=True).stdout).group(1))
    steps = max(100, int(round(args.work / grains / 10.0)) * 10)
    cmd = ["bash", str(ROOT / "deploy" / "bench" / "lammps_compare.sh"), "--spec", str(scene),
           "--bed", str(bed), "--steps", str(steps), "--ranks", "1 2", "--rounds", str(args.rounds)]
    with open(log, "a") as f:
        subprocess.run(cmd, check=True, stdout=f, stderr=subprocess.STDOUT, env={**os.environ, **MPI_ENV})
    work = pathlib.Path(re.findall(r"^logs: (\S+)/$", log.read_text(), re.M)[-1])
    rows = []
    for ranks in (1, 2):
        for phase, lammps_name in (("settling", "settle"), ("impact", "impact")):
            rounds = []
            for r in range(1, args.rounds + 1):
                c = crater_phase((ROOT / work / f"crater-{ranks}-{r}.log").read_text(), phase)
                c["lammps_seconds"] = lammps_seconds(ROOT / work / f"lammps-{lammps_name}-{ranks}rank-{r}.log")
                rounds.append(c)
            best = min(rounds, key=lambda c: c["seconds"])
            lammps_best = min(c["lammps_seconds"] for c in rounds)
            peak = number(r"^memory: process peak [0-9.]+ MiB = ([0-9.]+) bytes per grain",
                          (ROOT / work / f"crater-{ranks}-1.log").read_text())
            rows.append({"k": f"{k:g}", "grains": grains, "ranks": ranks, "phase": phase, "steps": steps,
                         "crater_speed": best["speed"],
                         "lammps_speed": grains * steps / (lammps_best * ranks),
                         "paired_ratio_median": statistics.median(c["lammps_seconds"] / c["seconds"] for c in rounds),
                         "paired_ratio_min": min(c["lammps_seconds"] / c["seconds"] for c in rounds),
                         "paired_ratio_max": max(c["lammps_seconds"] / c["seconds"] for c in rounds),
                         "list_share": best["list_share"], "list_builds": best["builds"],
                         "engine_bytes_per_grain": best["bytes"], "process_peak_bytes_per_grain": peak})
    return rows


def typed(row):
    """A table row read back: numbers as numbers."""
    return {key: value if key in ("k", "phase") else
            int(value) if key in ("grains", "ranks", "steps") else float(value)
            for key, value in row.items()}


def plot(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for (phase, ranks), style in {("settling", 1): "o-", ("settling", 2): "o--",
                                  ("impact", 1): "s-", ("impact", 2): "s--"}.items():
        sel = [r for r in rows if r["phase"] == phase and r["ranks"] == ranks]
        n = [r["grains"] for r in sel]
        ax.plot(n, [r["crater_speed"] for r in sel], style, color="C0" if phase == "settling" else "C1",
                label=f"crater {phase}, {ranks} rank(s)")
        if all(r["lammps_speed"] == r["lammps_speed"] for r in sel):
            ax.plot(n, [r["lammps_speed"] for r in sel], style, color="0.5", alpha=0.7,
                    label=f"LAMMPS {phase}, {ranks} rank(s)")
    ax.set_xscale("log")
    ax.set_xlabel("grains N")
    ax.set_ylabel("particle-steps / s / core")
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=7)
    ax.set_title("Throughput against N (the ladder's beds, φ ≈ 0.554)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--rungs", nargs="+", type=float, default=[3, 2, 1.5, 1])
    p.add_argument("--packing", default="554", choices=["554", "632"])
    p.add_argument("--rounds", type=int, default=2)
    p.add_argument("--work", type=float, default=1e8)
    p.add_argument("--bed", action="append", default=[], metavar="K=BED.h5")
    p.add_argument("--csv", type=pathlib.Path, default=ROOT / "docs" / "performance" / "cost_vs_n.csv")
    p.add_argument("--plot", type=pathlib.Path, default=None)
    args = p.parse_args()
    args.beds = {f"{float(k):g}": pathlib.Path(v) for k, v in (b.split("=", 1) for b in args.bed)}
    logs = ROOT / "out" / "bench" / "cost_vs_n"
    logs.mkdir(parents=True, exist_ok=True)
    # Rows of rungs not timed in this run are kept from the table (each run's figures are
    # comparable within that run only: the table says which run gave which rung by its log).
    timed = {f"{k:g}" for k in args.rungs}
    rows = []
    if args.csv.exists():
        with open(args.csv, newline="") as f:
            rows = [typed(r) for r in csv.DictReader(f) if r["k"] not in timed]
    for k in args.rungs:
        rows += time_rung(k, args.packing, args, logs)
        rows.sort(key=lambda r: (r["grains"], r["ranks"], r["phase"]))
        args.csv.parent.mkdir(parents=True, exist_ok=True)
        with open(args.csv, "w", newline="") as f:  # after every rung: a stopped run keeps its rungs
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    print(f"{'k':>4} {'grains':>7} {'ranks':>5} {'phase':>8} {'crater ps/s/c':>13} {'LAMMPS':>9} "
          f"{'ratio [min,max]':>18} {'lists':>6} {'B/grain':>8}")
    for r in rows:
        print(f"{r['k']:>4} {r['grains']:>7} {r['ranks']:>5} {r['phase']:>8} {r['crater_speed']:>13.3g} "
              f"{r['lammps_speed']:>9.3g} {r['paired_ratio_median']:>6.2f} [{r['paired_ratio_min']:.2f}, "
              f"{r['paired_ratio_max']:.2f}] {100 * r['list_share']:>5.1f}% {r['engine_bytes_per_grain']:>8.0f}")
    plot(rows, args.plot or args.csv.with_suffix(".png"))


if __name__ == "__main__":
    main()
