#!/usr/bin/python3
"""crater's speed beside LIGGGHTS 3.8's (the paper's engine) on the same impact (issue 29): the
same prepared bed struck by the same projectile (bed_to_liggghts.py, the law of
deploy/bench/liggghts_compare.sh), the same number of steps at crater's time step, on 1 and 2
ranks, the two codes alternating round by round so that both see the same machine.

- crater: `crater-bench --phase impact --steps N` (the projectile above the impact point a radius
  over the bed's highest grain top, moving down at V_p; LIGGGHTS' input starts it there too,
  bed_to_liggghts.py --bench-start), its impact phase's wall seconds (no set-up, no output).
- LIGGGHTS: `liggghts -in in.impact` on the same ranks, its "Loop time" (no set-up: reading the
  data file and the first neighbour build are outside it), the projectile's state written only
  once at the end and thermo every N/10 steps.
- particle-steps per second per core = grains × N / (seconds × ranks); the ratio of a round is
  LIGGGHTS' seconds over crater's; the table gives the fastest round of each code and the median
  [min, max] of the paired ratios.

  deploy/bench/liggghts_speed.py --spec SCENE.json --bed BED.h5 [--steps 2000] [--rounds 3]
                                 [--ranks 1 2] [--bench build/solver/crater-bench] [--out DIR]
                                 [--csv FILE]
Machine load matters: pause other heavy work while this runs.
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
MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1", "OMP_NUM_THREADS": "1"}
MPIRUN = ["mpirun", "--oversubscribe", "-np"]


def run(cmd, cwd=None):
    done = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, env={**os.environ, **MPI_ENV})
    if done.returncode != 0:
        sys.exit(f"liggghts_speed: {' '.join(map(str, cmd))} failed:\n{done.stdout[-2000:]}{done.stderr[-2000:]}")
    return done.stdout


def number(pattern, text, what):
    found = re.search(pattern, text, re.M)
    if not found:
        sys.exit(f"liggghts_speed: no {what} in the output:\n{text[-2000:]}")
    return float(found.group(1))


def crater_round(args, ranks):
    out = run(MPIRUN + [str(ranks), str(args.bench), "--spec", str(args.spec), "--bed", str(args.bed),
                        "--steps", str(args.steps), "--repeat", "1", "--phase", "impact"])
    return number(r"^impact phase: *([0-9.]+) s", out, "impact phase time")


def liggghts_round(args, ranks, work):
    run(MPIRUN + [str(ranks), args.liggghts, "-in", "in.impact", "-log", "log.liggghts", "-screen", "none",
                  "-echo", "none"], cwd=work)
    log = (work / "log.liggghts").read_text()
    if re.search(r"^Ave neighs/atom = 0$", log, re.M):
        sys.exit("liggghts_speed: LIGGGHTS' neighbour list is empty: no contacts")
    neighbour = re.search(r"^Neigh\s+time \(%\) = [0-9.eE+-]+ \(([0-9.]+)\)", log, re.M)  # share of the loop
    return number(r"^Loop time of ([0-9.eE+-]+) on", log, "Loop time"), float(neighbour.group(1)) if neighbour else None


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--spec", type=pathlib.Path, required=True)
    parser.add_argument("--bed", type=pathlib.Path, required=True)
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--ranks", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--bench", type=pathlib.Path, default=ROOT / "build" / "solver" / "crater-bench")
    parser.add_argument("--liggghts", default="liggghts")
    parser.add_argument("--bin-size", type=float, default=0.0,
                        help="LIGGGHTS' neigh_modify binsize (m); 0: its default, half the projectile's cutoff")
    parser.add_argument("--out", type=pathlib.Path, default=ROOT / "out" / "bench" / "liggghts_speed")
    parser.add_argument("--csv", type=pathlib.Path)
    args = parser.parse_args()
    # crater's impact step: what crater-bench prints (the spec's, checked as crater-solve does).
    probe = run([str(args.bench), "--spec", str(args.spec), "--bed", str(args.bed), "--steps", "1", "--repeat", "1",
                 "--phase", "impact"])
    dt = number(r"^time step: ([0-9.eE+-]+) s", probe, "time step")
    grains = int(number(r"^bed: ([0-9]+) grains", probe, "grain count"))
    work = args.out / f"{args.bed.stem}-{args.steps}-bin{args.bin_size:g}"
    run([sys.executable, str(ROOT / "deploy" / "bench" / "bed_to_liggghts.py"), "--bed", str(args.bed), "--spec",
         str(args.spec), "--out", str(work), "--time-step", repr(dt), "--steps", str(args.steps),
         "--trajectory-every", str(args.steps), "--bench-start", "--bin-size", repr(args.bin_size)])
    # LIGGGHTS answers -h and then exits 1 (Error::done): read its banner, not its exit code.
    banner = subprocess.run([args.liggghts, "-log", "none", "-h"], capture_output=True, text=True).stdout
    version = re.search(r"LIGGGHTS \(Version ([^,]*)", banner)
    print(f"{grains} grains, {args.steps} impact steps at dt = {dt:.4g} s; "
          f"{version.group(1) if version else '?'}; {args.rounds} rounds alternating", flush=True)
    rows = []
    for ranks in args.ranks:
        rounds = []
        for r in range(args.rounds):
            crater_s = crater_round(args, ranks)
            liggghts_s, neighbour_share = liggghts_round(args, ranks, work)
            rounds.append((crater_s, liggghts_s))
            print(f"  {ranks} rank(s), round {r + 1}: crater {crater_s:.3f} s, LIGGGHTS {liggghts_s:.3f} s "
                  f"(neighbour lists {neighbour_share} % of its loop), ratio {liggghts_s / crater_s:.3f}", flush=True)
        ratios = [l / c for c, l in rounds]
        speed = lambda s: grains * args.steps / (s * ranks)  # noqa: E731
        rows.append({"grains": grains, "ranks": ranks, "steps": args.steps, "liggghts_bin_size_m": args.bin_size,
                     "crater_speed": speed(min(c for c, _ in rounds)),
                     "liggghts_speed": speed(min(l for _, l in rounds)),
                     "ratio_median": statistics.median(ratios), "ratio_min": min(ratios),
                     "ratio_max": max(ratios), "rounds": args.rounds})
    print("| grains | ranks | crater (ps/s/core) | LIGGGHTS | LIGGGHTS/crater time, median [min, max] |")
    print("|---|---|---|---|---|")
    for row in rows:
        print(f"| {row['grains']} | {row['ranks']} | {row['crater_speed']:.3g} | {row['liggghts_speed']:.3g} | "
              f"{row['ratio_median']:.2f} [{row['ratio_min']:.2f}, {row['ratio_max']:.2f}] |")
    if args.csv:
        args.csv.parent.mkdir(parents=True, exist_ok=True)
        new = not args.csv.exists()
        with open(args.csv, "a", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            if new:
                writer.writeheader()
            writer.writerows(rows)


if __name__ == "__main__":
    main()
