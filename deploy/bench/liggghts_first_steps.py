#!/usr/bin/python3
"""crater and LIGGGHTS grain by grain over the first steps of a cleared impact (issue 27): where
the two codes' states part. Takes a liggghts_compare.sh --cleared case directory (its spec.json,
bed-cleared.h5 and liggghts/ input), runs LIGGGHTS for 0 and N steps with every grain's position,
velocity, force and torque dumped at full precision, and crater-solve for N steps on the cleared
bed, then compares each grain's position and velocity after N steps.

With --liggghts-forces the cleared bed's stored forces and torques (which crater's first half
kick uses, as a prepared bed's forces belong to its state) are replaced by LIGGGHTS' own at
step 0: a bed whose histories were zeroed by `liggghts_compare.py clear-histories` still holds
the forces of its uncleared state, so crater's first half kick then differs from LIGGGHTS'
(liggghts_compare.sh --cleared has given crater-cleared those forces since session 19; the
cases made before keep the uncleared bed's).

  deploy/bench/liggghts_first_steps.py CASE_DIR [--steps 1 10] [--liggghts-forces] [--out DIR]
  deploy/bench/liggghts_first_steps.py CASE_DIR --inject-into BED.h5
The second form only writes LIGGGHTS' step-0 forces and torques into BED.h5 (a cleared copy of
the case's bed, in place): what liggghts_compare.sh --cleared gives crater-cleared.
"""
import argparse
import json
import pathlib
import re
import shutil
import subprocess
import sys

import h5py
import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "deploy" / "bench"))
import liggghts_compare  # noqa: E402  (run_crater)
FULL = "%.17g"


def liggghts(case, steps, out, every_step=False, bed_alone=False):
    """LIGGGHTS' input of the case, stopped after `steps` with a full-precision dump; with
    every_step its neighbour lists are built at every step (neigh_modify check no); with
    bed_alone the projectile is first lifted clear of the bed (to the box's top)."""
    work = out / f"liggghts-{steps}{'-bed' if bed_alone else ''}"
    shutil.rmtree(work, ignore_errors=True)
    shutil.copytree(case / "liggghts", work)
    text = (work / "in.impact").read_text()
    if every_step:
        text = text.replace("every 1 check yes", "every 1 check no")
    if bed_alone:
        meta = json.loads((work / "liggghts.json").read_text())
        top = float(re.search(r"^\S+ (\S+) zlo zhi$", (work / "impact.data").read_text(), re.M).group(1))
        lift = f"set             atom {meta['projectile_atom']} z {top - 1.01 * meta['projectile_radius']:.17g}"
        text = re.sub(r"^(run\s+\d+)$", lift + "\n\\1", text, count=1, flags=re.M)
    columns = "id type x y z vx vy vz fx fy fz tqx tqy tqz"
    dump = f'write_dump      all custom final.dump {columns} modify format "%d %d {" ".join([FULL] * 12)}"'
    text = re.sub(r"^run\s+\d+$", f"run             {steps}", text, flags=re.M)
    text = re.sub(r"^write_dump .*$", dump, text, flags=re.M)
    (work / "in.impact").write_text(text)
    subprocess.run(["liggghts", "-in", "in.impact", "-log", "log.liggghts", "-screen", "none", "-echo", "none"],
                   cwd=work, check=True)
    return read_dump(work / "final.dump")


def read_dump(path):
    """The grains' columns (LIGGGHTS id order), in crater's axes: LIGGGHTS (x, y, z) is (x, −z, y)."""
    head, body = path.read_text().split("ITEM: ATOMS")
    lines = body.strip().split("\n")
    names = lines[0].split()
    data = np.array([[float(v) for v in line.split()] for line in lines[1:]])
    data = data[np.argsort(data[:, names.index("id")])]
    pick = lambda a, b, c: np.stack([data[:, names.index(a)], data[:, names.index(c)], -data[:, names.index(b)]], 1)
    return {"x": pick("x", "y", "z"), "v": pick("vx", "vy", "vz"), "f": pick("fx", "fy", "fz"),
            "t": pick("tqx", "tqy", "tqz")}


def crater(case, steps, bed, out, name="crater"):
    spec = json.loads((case / "spec.json").read_text())
    dt = json.loads((case / "liggghts" / "liggghts.json").read_text())["time_step"]
    spec["stop"].update(max_time=(steps - 0.5) * dt, rest_duration=(steps - 0.5) * dt)
    run = out / f"{name}-{steps}"
    liggghts_compare.run_crater(ROOT / "build/solver/crater-solve", spec, bed, run)
    with h5py.File(run / "result.h5", "r") as f:
        step = int(f["particles/bed/position/step"][-1])
        projectile = f["observables/projectile"]
        at = list(projectile["velocity/step"][:]).index(step)
        return {"ids": f["particles/bed/id"][:], "x": f["particles/bed/position/value"][-1],
                "v": f["particles/bed/velocity/value"][-1], "step": step,
                "x_projectile": projectile["position/value"][at], "v_projectile": projectile["velocity/value"][at]}


def inject_start_forces(case, bed, out):
    """LIGGGHTS' forces and torques at step 0 into the bed's stored ones (its grains come first,
    in the bed's order, then the projectile): the bed's alone, the projectile lifted clear, as a
    prepared bed's are (crater adds a new projectile's contact forces itself)."""
    start = liggghts(case, 0, out, bed_alone=True)
    with h5py.File(bed, "r+") as f:
        n = f["grains/id"].shape[0]
        f["grains/force"][...] = start["f"][:n]
        f["grains/torque"][...] = start["t"][:n]


def list_worst(case, bed, rows, dv, count, projectile):
    """The grains that part most, with how far each is from the bottom, the side wall and the
    projectile's surface (in its radii: below 1 it touches)."""
    spec = json.loads((case / "spec.json").read_text())
    with h5py.File(bed, "r") as f:
        x, r = f["grains/position"][:][rows], f["grains/radius"][:][rows]
        bottom = f["bottom_height"][()]
    radius = spec["container"]["diameter"] / 2
    projectile_radius = spec["projectile"]["diameter"] / 2
    for k in np.argsort(dv)[::-1][:count]:
        gap_bottom = (x[k, 1] - bottom) / r[k]
        gap_side = (radius - np.hypot(x[k, 0], x[k, 2])) / r[k]
        gap_projectile = (np.linalg.norm(x[k] - projectile) - projectile_radius) / r[k]
        print(f"  row {rows[k]}: |Δv| {dv[k]:.2e} m/s, gaps in r: bottom {gap_bottom:.6f}, side "
              f"{gap_side:.6f}, projectile {gap_projectile:.3f}")


def ulp_twin(bed, out):
    """A copy of the bed with every grain's velocity moved by one unit in the last place: crater
    against it shows how far rounding alone carries in as many steps."""
    twin = out / "bed-ulp-twin.h5"
    shutil.copyfile(bed, twin)
    with h5py.File(twin, "r+") as f:
        v = f["grains/velocity"][...]
        f["grains/velocity"][...] = np.nextafter(v, np.inf)
    return twin


def their_state(args, steps, out, twin):
    """The state crater is compared with: LIGGGHTS', or crater's own from the one-ulp twin."""
    if twin is None:
        return liggghts(args.case, steps, out, args.liggghts_every_step)
    run = crater(args.case, steps, twin, out, "twin")
    with h5py.File(twin, "r") as f:
        row_of = {g: k for k, g in enumerate(f["grains/id"][:])}
    order = np.argsort([row_of[g] for g in run["ids"]])
    return {"x": run["x"][order], "v": np.vstack([run["v"][order], run["v_projectile"]])}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("case", type=pathlib.Path)
    parser.add_argument("--steps", type=int, nargs="+", default=[1, 10])
    parser.add_argument("--liggghts-forces", action="store_true")
    parser.add_argument("--inject-into", type=pathlib.Path, help="only write LIGGGHTS' step-0 forces into this bed")
    parser.add_argument("--out", type=pathlib.Path)
    parser.add_argument("--worst", type=int, default=0, help="list the N grains that part most, with their walls")
    parser.add_argument("--liggghts-every-step", action="store_true",
                        help="LIGGGHTS builds its lists at every step: a parted pair's springs are "
                             "then released at once, as crater's are (otherwise at its next build)")
    parser.add_argument("--ulp-twin", action="store_true",
                        help="compare crater with itself on the bed with every velocity moved by one ulp")
    args = parser.parse_args()
    out = args.out or args.case / "first_steps"
    out.mkdir(parents=True, exist_ok=True)
    bed = args.case / "bed-cleared.h5"
    if args.inject_into:
        inject_start_forces(args.case, args.inject_into, out)
        return
    if args.liggghts_forces:
        bed = out / "bed-cleared-liggghts-forces.h5"
        shutil.copyfile(args.case / "bed-cleared.h5", bed)
        inject_start_forces(args.case, bed, out)
    with h5py.File(bed, "r") as f:  # LIGGGHTS id k + 1 is the bed's grain k
        row_of = {g: k for k, g in enumerate(f["grains/id"][:])}
    start = "LIGGGHTS' forces at step 0" if args.liggghts_forces else "the case's cleared bed"
    twin = ulp_twin(bed, out) if args.ulp_twin else None
    if twin:
        start += ", crater against its one-ulp twin"
    for steps in args.steps:
        theirs = their_state(args, steps, out, twin)
        ours = crater(args.case, steps, bed, out)
        rows = np.array([row_of[g] for g in ours["ids"]])
        dx = np.linalg.norm(ours["x"] - theirs["x"][rows], axis=1)
        dv = np.linalg.norm(ours["v"] - theirs["v"][rows], axis=1)
        speed = np.linalg.norm(ours["v"], axis=1)
        print(f"{args.case.name}, {start}, "
              f"after {steps} step(s) (crater's frame at step {ours['step']}): |Δx| median {np.median(dx):.2e} max "
              f"{dx.max():.2e} m; |Δv| median {np.median(dv):.2e} max {dv.max():.2e} m/s "
              f"(|v| median {np.median(speed):.2e}); projectile |Δv| "
              f"{np.linalg.norm(ours['v_projectile'] - theirs['v'][-1]):.2e} m/s")
        list_worst(args.case, bed, rows, dv, args.worst, ours["x_projectile"])


if __name__ == "__main__":
    main()
