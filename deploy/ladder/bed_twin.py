#!/usr/bin/python3
"""The bed twins' verdict (issue 29): is the ladder's fast k = 1 bed (0.4 T_R, calm at 10⁻³,
relaxed 0.005 s) the bed the k = 3 recipe's slow numerics (0.25 T_R, calm at 10⁻⁴, relaxed
0.01 s) make from the same pour, and does it give the same impact? Reads the two members that
`deploy/ladder/run_ladder.sh 1` archives, the slow twin (deploy/studies/ladder_k1_slow_bed_twin.json,
in docs/performance/bed_twin) and its pair, the rung's own member with the same seed and settling
friction, struck on the axis at h = 0.1 m (in docs/validation/ladder/data), and prints, as a
markdown table, each observable on both beds and their difference, beside the bed-to-bed spread of
one such impact at the coarser rungs.

The verdict rules (the issue's): φ within ± 0.003 of the slow bed's; each impact observable
within the bed-to-bed spread, i.e. |fast − slow| / slow at most the relative sd over beds of one
on-axis impact on the loose beds at h = 0.1 m, taken at the finest rung with at least 3 beds
(coarser rungs' spreads are printed beside it: the spread is a property of the recipe, read
relative to the mean because the observables themselves move with k). The two beds share their
pour (seed), so their difference should sit well inside the spread of independent beds.

  deploy/ladder/bed_twin.py [--twins DIR] [--validation DIR]
      (defaults: docs/performance/bed_twin and docs/validation)
"""
import argparse
import math
import pathlib
import sys

import pandas as pd

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path[:0] = [str(ROOT / "client" / "python"), str(ROOT / "deploy" / "validation")]
from validation_data import HEIGHT, SETTLING_FRICTION, point_stats  # noqa: E402 (the report's statistics)
PHI_TOLERANCE = 0.003
MIN_REFERENCE_BEDS = 3
TWIN_HEIGHT = 0.1
OBSERVABLES = {  # column: (symbol, unit, scale to the unit)
    "packing_fraction": ("φ", "", 1.0),
    "penetration_depth_m": ("δ", "mm", 1e3),
    "crater_diameter_bounded_m": ("D_c", "mm", 1e3),
    "stopping_time_90_s": ("t_90", "ms", 1e3),
    "peak_acceleration_g": ("a_y,peak", "g", 1.0),
}
COSTS = {"preparation_wall_seconds": "bed wall s", "wall_seconds": "impact wall s", "steps": "impact steps"}
# (label, runs table relative to --validation): the loose beds of each coarser rung at h = 0.1 m.
REFERENCES = [("k = 3", "data/validation_height_packing_runs.csv"),
              ("k = 2", "ladder/data/ladder_k2_h0.1_runs.csv"),
              ("k = 1.5", "ladder/data/ladder_k1.5_h0.1_runs.csv")]


def finished(path):
    """The SUCCEEDED rows of an archived runs table (empty when the file is missing)."""
    if not path.exists():
        return pd.DataFrame()
    table = pd.read_csv(path)
    return table[table["state"] == "SUCCEEDED"]


def on_axis_at_twin_height(runs):
    """The members struck on the container's axis from the twins' drop height."""
    return runs[(runs[HEIGHT] == TWIN_HEIGHT) & (runs["impact_x_m"] == 0.0) & (runs["impact_z_m"] == 0.0)]


def twin(path, like=None):
    """The one finished member of a runs table, or None while it runs; with `like` (a member) the
    one with its seed and settling friction, struck on the axis at the twins' height."""
    done = finished(path)
    if like is not None and not done.empty:
        done = on_axis_at_twin_height(
            done[(done["seed"] == like["seed"]) & (done[SETTLING_FRICTION] == like[SETTLING_FRICTION])])
    if len(done) > 1:
        raise SystemExit(f"bed_twin: {path} has {len(done)} such finished members, expected one")
    return None if done.empty else done.iloc[0]


def relative_spread(runs):
    """(n beds, {column: sd over beds / mean}) of one on-axis impact on the loose beds at h = 0.1 m
    (the highest settling friction of the table is its loose packing), finished members only."""
    runs = runs[runs["state"] == "SUCCEEDED"]
    axis = on_axis_at_twin_height(runs[runs[SETTLING_FRICTION] == runs[SETTLING_FRICTION].max()])
    if axis.empty:
        return 0, {c: math.nan for c in OBSERVABLES}
    stats = point_stats(axis, [HEIGHT], list(OBSERVABLES)).iloc[0]
    return int(stats["n"]), {c: stats[f"{c}_sd"] / stats[f"{c}_mean"] for c in OBSERVABLES}


def reference_spreads(validation_dir):
    """[(label, n beds, {column: relative sd})] of the rungs that have at least two beds."""
    out = []
    for label, relative in REFERENCES:
        runs = finished(validation_dir / relative)
        if runs.empty:
            continue
        n, spread = relative_spread(runs)
        if n > 1:
            out.append((label, n, spread))
    return out


def judged_spread(spreads):
    """The spread the verdict uses: the finest rung (the last listed) with enough beds."""
    usable = [s for s in spreads if s[1] >= MIN_REFERENCE_BEDS]
    return usable[-1] if usable else None


def verdict(column, fast, slow, reference):
    """'yes'/'no' for one observable: φ by its absolute tolerance, the rest by the spread."""
    if column == "packing_fraction":
        return "yes" if abs(fast - slow) <= PHI_TOLERANCE else "no"
    if reference is None or not math.isfinite(reference[2][column]):
        return "no spread yet"
    return "yes" if abs(fast - slow) / abs(slow) <= reference[2][column] else "no"


def table(fast, slow, spreads):
    """The markdown table of the pair: observables, then the costs."""
    reference = judged_spread(spreads)
    heads = " | ".join(f"bed-to-bed sd, {label} ({n} beds)" for label, n, _ in spreads)
    lines = [f"| observable | fast bed | slow bed | fast − slow | {heads} | within? |",
             "|---|---|---|---|" + "---|" * len(spreads) + "---|"]
    for column, (symbol, unit, scale) in OBSERVABLES.items():
        f, s = float(fast[column]), float(slow[column])
        if column == "packing_fraction":
            cells = [f"{f:.4f}", f"{s:.4f}", f"{f - s:+.4f} (± {PHI_TOLERANCE} allowed)"]
            cells += [f"{sp[column] * s:.4f}" for _, _, sp in spreads]
        else:
            cells = [f"{f * scale:.2f} {unit}", f"{s * scale:.2f} {unit}", f"{(f - s) / s:+.1%}"]
            cells += [f"{sp[column]:.1%}" for _, _, sp in spreads]
        lines.append(f"| {symbol} | " + " | ".join(cells) + f" | {verdict(column, f, s, reference)} |")
    for column, name in COSTS.items():
        f, s = float(fast[column]), float(slow[column])
        lines.append(f"| {name} | {f:.0f} | {s:.0f} | {f / s:.2f}× | " + " | " * len(spreads) + " |")
    judged = f"{reference[0]}'s" if reference else "no rung with 3 beds yet:"
    return "\n".join(lines) + f"\n\nThe verdicts use {judged} spread (deploy/ladder/bed_twin.py says why).\n"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--twins", type=pathlib.Path, default=ROOT / "docs/performance/bed_twin")
    parser.add_argument("--validation", type=pathlib.Path, default=ROOT / "docs/validation")
    args = parser.parse_args()
    slow = twin(args.twins / "ladder_k1_slow_bed_twin_runs.csv")
    if slow is None:
        print("bed_twin: not finished yet: the slow twin")
        return
    fast = twin(args.validation / "ladder/data/ladder_k1_h0.1_runs.csv", like=slow)
    if fast is None:
        print("bed_twin: not finished yet: the fast twin (the rung's own member)")
        return
    print(table(fast, slow, reference_spreads(args.validation)), end="")


if __name__ == "__main__":
    main()
