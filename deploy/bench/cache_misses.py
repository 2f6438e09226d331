#!/usr/bin/python3
"""Cache misses per particle-step against the number of grains (issue 29), counted rather than
timed: valgrind's cachegrind simulates a first-level data cache and a last-level cache (--d1,
--ll: size,associativity,line in bytes; by default this 2-core VM's as lscpu gives them, 48 KiB
per core and a 32 MiB L3: cachegrind's own detection reads a 384 MiB L3 from the VM's cpuid) under
`crater-bench --phase impact` on each given bed, so the counts do not depend on what else the
machine is doing. The bed's loading and the set-up are taken out by running each bed twice, for
S1 and S2 impact steps, and dividing the difference of the counts by (S2 − S1) × grains.

Prints per bed: grains, instructions, first-level data misses (D1) and last-level misses (LL,
reads and writes) per particle-step, and the share of data references that miss the last level.
If the step's cost per grain grows with N because its state no longer fits in the cache, the LL
misses per particle-step grow with N while the instructions per particle-step stay. With
--by-function the LL misses per particle-step are also split by the function they fall in (the
force loops, the integration, the list's motion check), from the same two runs.

  deploy/bench/cache_misses.py --spec SCENE.json --bed BED.h5 [--spec S --bed B ...]
                               [--steps 20 120] [--bench build/solver/crater-bench]
                               [--csv docs/performance/cache_misses.csv] [--by-function CSV]
                               [--bench-option=OPTION ...]
One rank, no MPI (cachegrind follows one process). About 50 times slower than the bench itself.
"""
import argparse
import csv
import os
import pathlib
import re
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[2]
EVENTS = ("Ir", "Dr", "Dw", "D1mr", "D1mw", "DLmr", "DLmw")


def counts(args, spec, bed, steps, work):
    """Cachegrind's totals of one crater-bench run, and the bed's grains."""
    out = work / f"cg-{bed.stem}-{steps}.out"
    bench = args.bench
    run = subprocess.run(["valgrind", "--tool=cachegrind", "--cache-sim=yes", f"--D1={args.d1}", f"--LL={args.ll}",
                          f"--cachegrind-out-file={out}",
                          str(bench), "--spec", str(spec), "--bed", str(bed), "--steps", str(steps), "--repeat", "1",
                          "--phase", "impact", *args.bench_option], capture_output=True, text=True,
                         env={**os.environ, "OMP_NUM_THREADS": "1"})
    if run.returncode != 0:
        sys.exit(f"cache_misses: crater-bench under cachegrind failed:\n{run.stderr[-2000:]}")
    text = out.read_text()
    events = re.search(r"^events: (.*)$", text, re.M).group(1).split()
    totals = [int(v) for v in re.search(r"^summary: (.*)$", text, re.M).group(1).split()]
    grains = int(re.search(r"^bed: ([0-9]+) grains", run.stdout, re.M).group(1))
    return dict(zip(events, totals)), grains, last_level_misses_by_function(text, events)


def function_name(symbol):
    """A demangled symbol without its namespace noise, template arguments and parameters:
    `void crater::(anonymous namespace)::wall_loop<...>(...)` gives `wall_loop`."""
    bare = symbol.replace("(anonymous namespace)::", "")
    depth, name = 0, ""
    for ch in bare:  # drop <...> (nested) and stop at the parameter list
        if ch == "<":
            depth += 1
        elif ch == ">":
            depth -= 1
        elif ch == "(" and depth == 0:
            break
        elif depth == 0:
            name += ch
    return name.split()[-1].split("::")[-1] if name.split() else symbol


def last_level_misses_by_function(text, events):
    """Last-level read and write misses summed per function (every line of a `fn=` block,
    inlined code included, counts for the function it was inlined into)."""
    read, write = events.index("DLmr"), events.index("DLmw")
    misses, current = {}, None
    for line in text.splitlines():
        if line.startswith("fn="):
            current = function_name(line[3:])
        elif current and line[:1].isdigit():
            values = [int(v) for v in line.split()[1:]]
            values += [0] * (len(events) - len(values))  # cachegrind drops trailing zeros
            misses[current] = misses.get(current, 0) + values[read] + values[write]
    return misses


def split_by_function(bed, grains, low, high, steps):
    """The LL misses per particle-step of each function that has at least 0.005 of them."""
    rows = []
    for name in sorted(high, key=lambda n: low.get(n, 0) - high[n]):
        share = (high[name] - low.get(name, 0)) / (steps * grains)
        if share >= 0.005:
            rows.append({"bed": bed.stem, "grains": grains, "function": name, "LL_misses": round(share, 4)})
            print(f"  {name}: {share:.3f} LL misses per particle-step", flush=True)
    return rows


def write_csv(path, rows):
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--spec", type=pathlib.Path, action="append", required=True)
    parser.add_argument("--bed", type=pathlib.Path, action="append", required=True)
    parser.add_argument("--steps", type=int, nargs=2, default=[20, 120])
    parser.add_argument("--bench", type=pathlib.Path, default=ROOT / "build" / "solver" / "crater-bench")
    parser.add_argument("--d1", default="49152,12,64", help="first-level data cache: size,assoc,line (bytes)")
    parser.add_argument("--ll", default="33554432,16,64", help="last-level cache: size,assoc,line (bytes)")
    parser.add_argument("--bench-option", action="append", default=[],
                        help="passed on to crater-bench (e.g. --bench-option=--order --bench-option=morton)")
    parser.add_argument("--csv", type=pathlib.Path)
    parser.add_argument("--by-function", type=pathlib.Path, help="CSV of LL misses per particle-step by function")
    args = parser.parse_args()
    if len(args.spec) != len(args.bed):
        sys.exit("cache_misses: give one --spec per --bed")
    s1, s2 = args.steps
    rows, by_function = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for spec, bed in zip(args.spec, args.bed):
            low, grains, low_fn = counts(args, spec, bed, s1, pathlib.Path(tmp))
            high, _, high_fn = counts(args, spec, bed, s2, pathlib.Path(tmp))
            per = {e: (high[e] - low[e]) / ((s2 - s1) * grains) for e in EVENTS}
            refs = per["Dr"] + per["Dw"]
            rows.append({"bed": bed.stem, "grains": grains, "instructions": per["Ir"], "data_refs": refs,
                         "D1_misses": per["D1mr"] + per["D1mw"], "LL_misses": per["DLmr"] + per["DLmw"],
                         "LL_miss_share": (per["DLmr"] + per["DLmw"]) / refs,
                         "D1_config": args.d1, "LL_config": args.ll})
            print(f"{bed.stem}: {grains} grains; per particle-step {per['Ir']:.0f} instructions, {refs:.0f} data "
                  f"references, {rows[-1]['D1_misses']:.2f} D1 misses, {rows[-1]['LL_misses']:.3f} LL misses "
                  f"({100 * rows[-1]['LL_miss_share']:.2f} % of references); D1 {args.d1}, LL {args.ll}", flush=True)
            by_function += split_by_function(bed, grains, low_fn, high_fn, s2 - s1)
    if args.csv:
        write_csv(args.csv, rows)
    if args.by_function and by_function:
        write_csv(args.by_function, by_function)


if __name__ == "__main__":
    main()
