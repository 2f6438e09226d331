#!/usr/bin/python3
"""The round-off spread of a crater − LIGGGHTS pair (issue 27): the same impact as a case of
deploy/bench/liggghts_compare.sh --cleared, crater alone on the case's cleared bed, with the
impact point moved by 0.1 µm (+x, −x, +z), and once on 2 ranks at the same point (the same
law with every grain's forces summed in another order, as another code sums them: a
perturbation of every grain from the first step, where the shift perturbs the projectile
alone). A granular impact is chaotic, so both, far below any physical scale, move the
observables; a crater − LIGGGHTS difference no larger than they do shows no term of the law.

Prints per case each observable's crater-cleared value, its largest |change| over the three
shifts and its change on 2 ranks, and writes them as rows (case, run, observable values) to
--csv.

  deploy/bench/roundoff_spread.py CASE_DIR [CASE_DIR ...] [--shift 1e-7] [--csv OUT.csv]
CASE_DIR: a liggghts_compare.sh --cleared output directory (spec.json, bed-cleared.h5,
crater-cleared/). Each run goes into CASE_DIR/roundoff/<name>/ and is not run again.
"""
import argparse
import copy
import csv
import json
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "deploy" / "bench"))
import liggghts_compare  # noqa: E402  (the observables of both codes, one transcription)
from liggghts_pairs import OBSERVABLES  # noqa: E402

SHIFTS = {"+x": (1.0, 0.0), "-x": (-1.0, 0.0), "+z": (0.0, 1.0)}
TWO_RANKS = "2 ranks"
MPIRUN = ["mpirun", "--oversubscribe", "-np", "2"]


def shifted_run(case, name, step, solver):
    """crater-solve on the case's cleared bed with the point moved by `step` along `name`
    (SHIFTS), or at the case's point on 2 ranks (TWO_RANKS)."""
    target = case / "roundoff" / name.replace(" ", "_")
    if not (target / "summary.json").exists():
        shifted = copy.deepcopy(json.loads((case / "spec.json").read_text()))
        point = shifted["projectile"].setdefault("impact_point", {"x": 0.0, "z": 0.0})
        dx, dz = SHIFTS.get(name, (0.0, 0.0))
        point["x"] = float(point.get("x", 0.0)) + dx * step
        point["z"] = float(point.get("z", 0.0)) + dz * step
        liggghts_compare.run_crater(solver, shifted, case / "bed-cleared.h5", target,
                                    MPIRUN if name == TWO_RANKS else ())
    return observables_of(target)


def observables_of(run):
    record, _, spec = liggghts_compare.read_crater(str(run))
    return liggghts_compare.observables(record, liggghts_compare.scene_of(spec))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("cases", nargs="+", type=pathlib.Path)
    parser.add_argument("--shift", type=float, default=1e-7, help="the point's move, m (default 0.1 µm)")
    parser.add_argument("--solver", type=pathlib.Path, default=ROOT / "build" / "solver" / "crater-solve")
    parser.add_argument("--csv", type=pathlib.Path)
    args = parser.parse_args()
    rows = []
    for case in args.cases:
        base = observables_of(case / "crater-cleared")
        runs = {name: shifted_run(case, name, args.shift, args.solver) for name in [*SHIFTS, TWO_RANKS]}
        rows.append({"case": case.name, "run": "crater-cleared", **{k: base[k] for k, _ in OBSERVABLES}})
        rows += [{"case": case.name, "run": name, **{k: o[k] for k, _ in OBSERVABLES}} for name, o in runs.items()]
        print(f"{case.name}: value; largest |change| over the shifts {', '.join(SHIFTS)} of {args.shift:g} m; "
              f"change on 2 ranks")
        for key, label in OBSERVABLES:
            spread = max(abs(runs[name][key] - base[key]) for name in SHIFTS)
            print(f"  {label:20s} {base[key]:12.6g} {spread:10.3g} {runs[TWO_RANKS][key] - base[key]:+10.3g}")
    if args.csv:
        args.csv.parent.mkdir(parents=True, exist_ok=True)
        with open(args.csv, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)


if __name__ == "__main__":
    main()
