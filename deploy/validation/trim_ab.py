#!/usr/bin/python3
"""The trim-rule A/B's table (issue 27), from what deploy/validation/trim_ab.sh archived: six
pours of the loose paper_k3 bed (seeds 1–6), each trimmed three ways and struck at h = 0.1 m on
the axis. Each rule is paired with the default ("centres": centres above the lowest column top
deleted) on the same seed, so the pour's own randomness cancels; the table gives each observable's
paired difference, mean ± 95 % interval over the seeds (Student's t), beside the default's
seed-to-seed standard deviation (the bed-to-bed spread a difference has to beat).

- V_y(t): the projectile's vertical velocity t after touch (t = 0 when its bottom reaches y = 0,
  the bed's surface), interpolated in the result's kinematics (every 20 µs).
- a_y,peak, δ, D_c: the run summary's peak_acceleration_g (the 100 µs window), penetration_depth_m
  and crater_diameter_m (the rim-to-rim definition of docs/validation.md).

With --beds (the study's bed cache) it also draws the top layer of each rule's beds
(deploy/validation/top_layer.py) into --out/top_layer.{csv,png}.

usage: deploy/validation/trim_ab.py --archive docs/validation/trim_ab/data [--beds out/trim_ab/beds]
                                    [--out docs/validation/trim_ab]
Writes --out/trim_ab.csv (one row per member) and prints the table as Markdown.
"""
import argparse
import pathlib
import subprocess
import sys

import numpy as np
import pandas as pd

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from validation_data import read_series  # noqa: E402
from verdicts import t_factor  # noqa: E402

STUDY = "trim_rule_ab"
DEFAULT = "centres"
PROBES_S = (1e-3, 2.5e-3, 5e-3)
OBSERVABLES = [("V_y_1ms_m_s", "V_y(1 ms) (m/s)", 1.0), ("V_y_2.5ms_m_s", "V_y(2.5 ms) (m/s)", 1.0),
               ("V_y_5ms_m_s", "V_y(5 ms) (m/s)", 1.0), ("peak_acceleration_g", "a_y,peak (g)", 1.0),
               ("penetration_depth_m", "δ (mm)", 1e3), ("crater_diameter_m", "D_c (mm)", 1e3),
               ("grains", "grains", 1.0), ("packing_fraction", "φ", 1.0)]


def members(archive):
    runs = pd.read_csv(archive / f"{STUDY}_runs.csv")
    runs = runs[runs["state"] == "SUCCEEDED"].copy()
    series = [read_series(archive / "results" / f"{job}.h5") for job in runs["job_id"]]
    for probe in PROBES_S:
        runs[f"V_y_{probe * 1e3:g}ms_m_s"] = [float(np.interp(probe, s.t, s.v)) for s in series]
    return runs


def table(runs):
    wide = runs.pivot_table(index="seed", columns="trim", values=[c for c, _, _ in OBSERVABLES])
    lines = ["| rule | pairs | " + " | ".join(label for _, label, _ in OBSERVABLES) + " |",
             "|---|---|" + "---|" * len(OBSERVABLES)]
    base = {c: wide[c][DEFAULT] * scale for c, _, scale in OBSERVABLES}
    lines.append(f"| {DEFAULT} (mean; sd over seeds) | {base['packing_fraction'].count()} | " + " | ".join(
        f"{base[c].mean():.4g} (sd {base[c].std(ddof=1):.2g})" for c, _, _ in OBSERVABLES) + " |")
    for rule in [r for r in wide["packing_fraction"].columns if r != DEFAULT]:
        cells = []
        for column, _, scale in OBSERVABLES:
            d = (wide[column][rule] * scale - base[column]).dropna()
            half = t_factor(len(d)) * d.std(ddof=1) / np.sqrt(len(d))
            cells.append(f"{d.mean():+.3g} ± {half:.2g}")
        lines.append(f"| {rule} − {DEFAULT} | {len(d)} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--archive", type=pathlib.Path, default=pathlib.Path("docs/validation/trim_ab/data"))
    parser.add_argument("--beds", type=pathlib.Path)
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("docs/validation/trim_ab"))
    args = parser.parse_args()
    runs = members(args.archive)
    args.out.mkdir(parents=True, exist_ok=True)
    keep = ["trim", "seed", "job_id", "grains", "packing_fraction", "bed_height_m"] + \
        [c for c, _, _ in OBSERVABLES if c not in ("grains", "packing_fraction")]
    runs[keep].sort_values(["trim", "seed"]).to_csv(args.out / "trim_ab.csv", index=False, float_format="%.6g")
    print(table(runs))
    if args.beds:
        subprocess.run([sys.executable, str(HERE / "top_layer.py"), "--beds", str(args.beds),
                        "--out", str(args.out)], check=True)


if __name__ == "__main__":
    main()
