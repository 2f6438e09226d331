#!/usr/bin/python3
"""crater beside LIGGGHTS 3.8 on several beds, impact points and heights (issue 27): runs
deploy/bench/liggghts_compare.sh --cleared once per (bed, height, point), each into a directory
of its own under --out (a case whose report.json exists is not run again, so the sweep resumes
where it stopped), then tabulates each observable's paired difference crater − LIGGGHTS (crater
with the bed's contact histories kept, and cleared as LIGGGHTS starts) per height. With
--liggghts-every-step each case also runs LIGGGHTS with its lists built at every step (a parted
pair's springs released at once, as crater's are; ≈ 14× LIGGGHTS' CPU time on paper_k3), and the
table gains crater cleared − that run (the law alone) and that run − LIGGGHTS (what LIGGGHTS'
keeping a parted pair's springs until its next list build does). --rerun-crater runs crater
again in finished cases, keeping their LIGGGHTS runs.

The pairs are matched on the same bed and point; the two points of one bed share that bed, so
they are averaged first and the mean ± 95 % interval (Student's t) is taken over the beds, as the
validation report does.

usage: deploy/bench/liggghts_pairs.py --beds BED.h5 [BED.h5 ...] [--heights 0.1 1.0]
           [--points 0,0 0.006,0] [--spec deploy/scenes/paper_k3.json] [--out out/bench/liggghts_pairs]
           [--liggghts-every-step] [--rerun-crater] [--table-only] [--csv docs/model/liggghts_pairs.csv]
Writes pairs.csv (one row per case and crater run; with --csv a copy there too) and prints the
table as Markdown.
"""
import argparse
import json
import math
import pathlib
import shutil
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
OBSERVABLES = [("delta_mm", "δ (mm)"), ("D_c_mm", "D_c (mm)"), ("D_0_mm", "D_0 (mm)"), ("t_90_ms", "t_90 (ms)"),
               ("a_peak_g", "a_y,peak (g)"), ("V_y_1ms_m_s", "V_y(1 ms) (m/s)"), ("V_y_2.5ms_m_s", "V_y(2.5 ms) (m/s)"),
               ("V_y_5ms_m_s", "V_y(5 ms) (m/s)"), ("V_y_20ms_m_s", "V_y(20 ms) (m/s)")]


def case_dir(out, bed, height, point):
    return out / f"{bed.stem}-h{height:g}-x{point[0]:g}-z{point[1]:g}"


def run_case(args, bed, height, point):
    target = case_dir(args.out, bed, height, point)
    if args.rerun_crater and (target / "report.json").exists() and not (target / "crater-rerun").exists():
        # crater's runs again (another engine); liggghts_compare.sh keeps LIGGGHTS' (same input).
        for old in [target / "report.json", *target.glob("crater-kept*"), *target.glob("crater-cleared*")]:
            shutil.rmtree(old) if old.is_dir() else old.unlink()
        (target / "crater-rerun").touch()
    if (target / "report.json").exists():
        return
    command = ["bash", str(ROOT / "deploy/bench/liggghts_compare.sh"), "--spec", str(args.spec), "--bed", str(bed),
               "--height", f"{height:g}", "--impact-point", f"{point[0]:g},{point[1]:g}", "--cleared",
               "--out", str(target)] + (["--liggghts-every-step"] if args.liggghts_every_step else [])
    print("==", " ".join(command), flush=True)
    subprocess.run(command, check=True)


# (run, reference, label) of each paired difference, where a case has both runs.
COMPARISONS = [("crater crater-kept", "LIGGGHTS 3.8", "kept − LIGGGHTS"),
               ("crater crater-cleared", "LIGGGHTS 3.8", "cleared − LIGGGHTS"),
               ("crater crater-cleared", "LIGGGHTS every-step", "cleared − LIGGGHTS every-step"),
               ("LIGGGHTS every-step", "LIGGGHTS 3.8", "LIGGGHTS every-step − LIGGGHTS")]


def rows(args):
    import pandas as pd
    table = []
    for bed in args.beds:
        for height in args.heights:
            for point in args.points:
                path = case_dir(args.out, bed, height, point) / "report.json"
                if not path.exists():
                    continue
                report = json.loads(path.read_text())
                for run, reference, label in COMPARISONS:
                    if run not in report or reference not in report:
                        continue
                    row = {"bed": bed.stem, "height_m": height, "x_m": point[0], "z_m": point[1],
                           "comparison": label}
                    for key, _ in OBSERVABLES:
                        row[key] = report[run].get(key, math.nan) - report[reference].get(key, math.nan)
                        row[f"reference_{key}"] = report[reference].get(key, math.nan)
                    table.append(row)
    return pd.DataFrame(table)


def markdown(table):
    from scipy import stats
    lines = ["| h (m) | difference | sample | " + " | ".join(label for _, label in OBSERVABLES) + " |",
             "|---|---|---|" + "---|" * len(OBSERVABLES)]
    labels = [label for _, _, label in COMPARISONS]
    groups = table.groupby(["height_m", "comparison"])
    for height, label in sorted(groups.groups, key=lambda g: (g[0], labels.index(g[1]))):
        group = groups.get_group((height, label))
        per_bed = group.groupby("bed")[[k for k, _ in OBSERVABLES]].mean()
        n = len(per_bed)
        cells = []
        for key, _ in OBSERVABLES:
            mean, sd = per_bed[key].mean(), per_bed[key].std(ddof=1)
            half = stats.t.ppf(0.975, n - 1) * sd / math.sqrt(n) if n > 1 else math.nan
            cells.append(f"{mean:+.3g} ± {half:.2g}" if n > 1 else f"{mean:+.3g}")
        lines.append(f"| {height:g} | {label} | {n} beds, {len(group)} pairs | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--beds", nargs="+", type=pathlib.Path, required=True)
    parser.add_argument("--heights", nargs="+", type=float, default=[0.1, 1.0])
    parser.add_argument("--points", nargs="+", default=["0,0", "0.006,0"])
    parser.add_argument("--spec", type=pathlib.Path, default=ROOT / "deploy/scenes/paper_k3.json")
    parser.add_argument("--out", type=pathlib.Path, default=ROOT / "out/bench/liggghts_pairs")
    parser.add_argument("--table-only", action="store_true", help="tabulate what has finished, run nothing")
    parser.add_argument("--liggghts-every-step", action="store_true",
                        help="also run LIGGGHTS with its lists built at every step")
    parser.add_argument("--rerun-crater", action="store_true",
                        help="run crater again in every finished case (once: a crater-rerun mark), "
                             "keeping its LIGGGHTS runs")
    parser.add_argument("--csv", type=pathlib.Path, help="also write the pairs' rows here (small: to commit)")
    args = parser.parse_args()
    args.points = [tuple(float(v) for v in p.split(",")) for p in args.points]
    args.out.mkdir(parents=True, exist_ok=True)
    if not args.table_only:
        for height in args.heights:  # every bed at one height first: a table per height comes sooner
            for bed in args.beds:
                for point in args.points:
                    run_case(args, bed, height, point)
    table = rows(args)
    if not len(table):
        sys.exit("liggghts_pairs: no case has finished yet")
    table.to_csv(args.out / "pairs.csv", index=False, float_format="%.6g")
    if args.csv:
        args.csv.parent.mkdir(parents=True, exist_ok=True)
        table.to_csv(args.csv, index=False, float_format="%.6g")
    print(markdown(table))


if __name__ == "__main__":
    main()
