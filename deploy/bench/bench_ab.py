#!/usr/bin/env python3
"""A/B of crater-bench variants on one bed: each variant (a crater-bench binary with its own
options) runs once per round and rank count, in turn, so that all see the same machine load;
then per rank count and phase: each variant's fastest round (particle-steps/s/core), its list
builds, list share of the step and memory, and each round's time ratio against the first
variant (> 1: faster than it), median [min, max] over the rounds, and the same ratio of the
forces' time per step alone (the contact loops: pairs, walls, projectile).

  deploy/bench/bench_ab.py --spec SCENE.json --bed BED.h5 [--steps N] [--rounds R]
      [--ranks 1 2] [--phase impact] --variant NAME=CRATER_BENCH[:OPTIONS] ...

e.g. --variant "plain=build/solver/crater-bench:--hot-skin 1"
     --variant "hot4=build/solver/crater-bench:--hot-skin 4"
Logs go to out/bench/bench_ab/. Run it on an otherwise idle machine (docs/performance.md says
which figures came from it).
"""
import argparse
import os
import re
import shlex
import statistics
import subprocess
import sys
from pathlib import Path

PHASES = {"settle": ["settling"], "impact": ["impact"], "both": ["settling", "impact"]}


def parse_variant(text):
    name, sep, rest = text.partition("=")
    if not sep or not name or not rest:
        raise argparse.ArgumentTypeError(f"--variant takes NAME=CRATER_BENCH[:OPTIONS], got {text!r}")
    binary, _, options = rest.partition(":")
    return name, binary, shlex.split(options)


def run(variant, ranks, args, log):
    name, binary, options = variant
    launch = ["mpirun", "--oversubscribe", "-np", str(ranks)] if ranks > 1 else []
    command = launch + [binary, "--spec", args.spec, "--bed", args.bed, "--steps", str(args.steps),
                        "--repeat", "1", "--phase", args.phase] + options
    with open(log, "w") as out:
        subprocess.run(command, stdout=out, stderr=subprocess.STDOUT, check=True)


def figures(log, phase):
    text = Path(log).read_text()
    seconds = re.search(rf"^{phase} phase:\s*([0-9.]+) s.*\((\d+) list builds\)", text, re.M)
    per_step = re.search(rf"^{phase} per step.*?integrate ([0-9.]+).*?lists ([0-9.]+).*?ghosts "
                         r"([0-9.]+).*?forces ([0-9.]+).*?reductions ([0-9.]+)", text, re.M)
    memory = re.search(rf"^{phase} memory: engine state (\d+) bytes per grain allocated, (\d+) in use",
                       text, re.M)
    grains = int(re.search(r"^bed: (\d+) grains", text, re.M).group(1))
    parts = [float(x) for x in per_step.groups()]
    return {"seconds": float(seconds.group(1)), "builds": int(seconds.group(2)),
            "list_share": parts[1] / sum(parts), "forces": parts[3],
            "force_share": parts[3] / sum(parts), "grains": grains,
            "allocated": int(memory.group(1)), "in_use": int(memory.group(2))}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--spec", required=True)
    parser.add_argument("--bed", required=True)
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--ranks", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--phase", choices=sorted(PHASES), default="impact")
    parser.add_argument("--variant", type=parse_variant, action="append", required=True)
    args = parser.parse_args()
    if len(args.variant) < 2:
        parser.error("give at least two --variant")
    for path in (args.spec, args.bed):
        if not Path(path).is_file():
            parser.error(f"no such file: {path}")
    os.environ.update(OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1",
                      OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    work = Path("out/bench/bench_ab")
    work.mkdir(parents=True, exist_ok=True)
    cpu = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
    model = re.search(r"^Model name:\s*(.*)$", cpu, re.M)
    print(f"machine: {os.cpu_count()} cores, {model.group(1) if model else '?'}, "
          f"load {' '.join(Path('/proc/loadavg').read_text().split()[:3])}")
    logs = {}
    for round_ in range(1, args.rounds + 1):
        for ranks in args.ranks:
            for variant in args.variant:
                log = work / f"{variant[0]}-{ranks}-{round_}.log"
                run(variant, ranks, args, log)
                logs[(variant[0], ranks, round_)] = log
    print(f"{args.steps} steps per phase, {args.rounds} rounds; ratio: first variant's time / this one's")
    first = args.variant[0][0]
    for ranks in args.ranks:
        for phase in PHASES[args.phase]:
            for name, _, _ in args.variant:
                rounds = [figures(logs[(name, ranks, r)], phase) for r in range(1, args.rounds + 1)]
                base = [figures(logs[(first, ranks, r)], phase) for r in range(1, args.rounds + 1)]
                best = min(rounds, key=lambda f: f["seconds"])
                rate = best["grains"] * args.steps / (best["seconds"] * ranks)
                ratios = sorted(b["seconds"] / f["seconds"] for b, f in zip(base, rounds))
                forces = sorted(b["forces"] / f["forces"] for b, f in zip(base, rounds))
                print(f"{ranks} rank(s) {phase:8s} {name:10s} {rate:.3g} particle-steps/s/core, "
                      f"{best['builds']} list builds, lists {100 * best['list_share']:.1f} % of the step, "
                      f"forces {100 * best['force_share']:.1f} %, "
                      f"{best['allocated']} B/grain allocated ({best['in_use']} in use); "
                      f"{first}/{name} time {statistics.median(ratios):.3f} "
                      f"[{ratios[0]:.3f}, {ratios[-1]:.3f}], forces' time {statistics.median(forces):.3f} "
                      f"[{forces[0]:.3f}, {forces[-1]:.3f}]")
    print(f"logs: {work}/")


if __name__ == "__main__":
    sys.exit(main())
