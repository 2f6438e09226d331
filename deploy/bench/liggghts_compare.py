#!/usr/bin/python3
"""crater beside LIGGGHTS on the same bed: the helpers of liggghts_compare.sh.

  liggghts_compare.py spec --spec SCENE.json --out SPEC.json [--rayleigh-fraction F]
                           [--height H] [--impact-point X,Z] [--max-time T]
      a copy of the scene for the comparison: the time step's fraction, the drop height, the
      impact point, a run of exactly T (0.04 s), and the projectile recorded every step
      (outputs.kinematics_interval), so that both codes' records have the same resolution.
  liggghts_compare.py steps --spec SPEC.json
      crater's time step for that spec and the number of steps of its max_time.
  liggghts_compare.py check-bed --bed BED.h5 --spec SPEC.json
      refuses (exit 1) a bed that crater-solve would relax again before striking it, because it
      was settled with another grain modulus or contact law than the spec's (impact_run.cpp's
      needs_relaxation): crater would strike the relaxed bed, LIGGGHTS the file's.
  liggghts_compare.py clear-histories --bed BED.h5 --out CLEARED.h5
      a copy of the bed whose contact histories (tangential and rolling springs, grain-grain
      and grain-wall) are zero, as LIGGGHTS starts from its data file.
  liggghts_compare.py crater-diff RUN_A RUN_B [--json OUT]   (two crater runs of one case)
  liggghts_compare.py report --crater DIR [--crater DIR ...] --liggghts DIR
      [--liggghts-every-step DIR] [--json OUT]
      the observables of each run on the same definitions and from the same code: crater's
      result.h5 and LIGGGHTS' trajectory.txt / final.dump both go through observables() below,
      a transcription of solver/crater/diagnostics/projectile_probe.cpp and height_map.cpp
      (crater's own summary.json values are printed beside its row as the check of the
      transcription). Prints one row per run and crater − LIGGGHTS per observable. Refuses a
      crater run that relaxed its bed first (summary.json's model.bed_relaxed_to_model).
"""

import argparse
import json
import math
import os
import pathlib
import shutil
import subprocess
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bed_to_lammps import DEFAULT_GRAIN, field, load_bed, material, rayleigh_time  # noqa: E402

PROBE_TIMES = (1e-3, 2.5e-3, 5e-3, 10e-3, 20e-3)  # s after touch: V_y(t), a_y(t) columns
CURVE_WINDOW = 1e-3  # s: a_y(t) is compared boxcar-averaged over 1 ms (docs/model.md's a_y curve)


# ---- the spec and the bed ------------------------------------------------------------------------

def write_spec(args):
    with open(args.spec) as f:
        spec = json.load(f)
    numerics = spec.setdefault("numerics", {})
    if args.rayleigh_fraction:
        numerics["rayleigh_fraction"] = args.rayleigh_fraction
    proj = spec.setdefault("projectile", {})
    if args.height:
        proj["drop_height"] = args.height
        proj.pop("impact_speed", None)
        proj.pop("impactSpeed", None)
    if args.impact_point:
        x, z = (float(v) for v in args.impact_point.split(","))
        proj["impact_point"] = {"x": x, "z": z}
    # Every step: the observables then come from records of the same resolution in both codes.
    spec.setdefault("outputs", {})["kinematics_interval"] = 1e-9
    # Both codes run for exactly max_time: crater's rest rule could otherwise end its run first
    # (a rest as long as the run is never reached: the projectile moves at first).
    stop = spec.setdefault("stop", {})
    stop["max_time"] = args.max_time
    stop["rest_duration"] = args.max_time
    with open(args.out, "w") as f:
        json.dump(spec, f, indent=1)


def time_step(spec):
    """crater's dt: rayleigh_fraction x T_R of the smallest grain (time_step.cpp), the grain
    modulus scaled by model.stiffness_scale; numerics.time_step when given."""
    numerics = field(spec, "numerics", {})
    given = float(field(numerics, "time_step", 0.0) or 0.0)
    if given > 0.0:
        return given
    grain = dict(material(spec, "grain", DEFAULT_GRAIN))
    grain["youngs_modulus"] *= float(field(field(spec, "model", {}), "stiffness_scale", 1.0) or 1.0)
    d_min = min(float(field(c, "diameter")) for c in field(spec, "size_distribution", []))
    return float(field(numerics, "rayleigh_fraction", 0.1)) * rayleigh_time(0.5 * d_min, grain)


def print_steps(args):
    with open(args.spec) as f:
        spec = json.load(f)
    dt = time_step(spec)
    # crater steps until its time reaches max_time: the last step ends at or just past it.
    print(repr(dt), math.ceil(float(field(field(spec, "stop", {}), "max_time")) / dt - 1e-9))


# crater's contact law when the spec leaves a field out (contact_sub_models.hpp), and what a bed
# written before the law was part of the bed spec was settled with (spec_adapter.cpp's
# bed_contact_law).
DEFAULT_CONTACT_LAW = {"rolling": "epsd2", "tangential": "liggghts",
                       "rolling_stiffness_factor": 2.25, "rolling_viscous_damping": 0.0}
UNRECORDED_CONTACT_LAW = dict(DEFAULT_CONTACT_LAW, rolling="angle_spring", tangential="lammps")


def contact_law(spec, absent):
    """The four fields crater compares (ContactSubModels' ==); `absent` when the spec has no
    contact_law at all."""
    law = field(spec, "contact_law")
    if law is None:
        return dict(absent)
    return {k: (v if field(law, k) is None else type(v)(field(law, k)))
            for k, v in DEFAULT_CONTACT_LAW.items()}


def bed_mismatches(bed_spec, spec):
    """What makes crater-solve relax the bed again before the impact (impact_run.cpp's
    needs_relaxation: the grain modulus, model.stiffness_scale applied, or the contact law
    differs from the one the bed was settled with). bed_spec: the bed file's bed_spec_json."""
    out = []
    grain = field(field(bed_spec, "materials", {}), "grain", {})
    bed_e = float(field(grain, "youngs_modulus", 0.0) or 0.0)
    e = material(spec, "grain", DEFAULT_GRAIN)["youngs_modulus"] * float(
        field(field(spec, "model", {}), "stiffness_scale", 1.0) or 1.0)
    if bed_e > 0.0 and abs(bed_e - e) > 1e-9 * e:
        out.append(f"grain modulus {bed_e:.6g} Pa (the spec's: {e:.6g} Pa)")
    bed_law = contact_law(bed_spec, UNRECORDED_CONTACT_LAW)
    law = contact_law(spec, DEFAULT_CONTACT_LAW)
    for k, v in law.items():
        if bed_law[k] != v:
            out.append(f"contact_law.{k} {bed_law[k]} (the spec's: {v})")
    return out


def check_bed(args):
    with h5py.File(args.bed, "r") as f:
        raw = f["bed_spec_json"][()]
    bed_spec = json.loads(raw.decode() if isinstance(raw, bytes) else raw)
    with open(args.spec) as f:
        spec = json.load(f)
    mismatches = bed_mismatches(bed_spec, spec)
    if mismatches:
        sys.exit(f"liggghts_compare: the bed {args.bed} was settled with {', '.join(mismatches)}: "
                 "crater-solve would relax it with the spec's law first and strike that bed, "
                 "LIGGGHTS the file's unrelaxed one. Leave out --bed (the bed is then prepared "
                 "with the spec) or give a bed settled with the spec's law and moduli.")


def clear_histories(args):
    """Zero every history dataset of the bed (contacts/* but the ids; grains' wall springs)."""
    shutil.copyfile(args.bed, args.out)
    cleared = []
    with h5py.File(args.out, "r+") as f:
        def visit(name, obj):
            if not isinstance(obj, h5py.Dataset) or obj.dtype.kind != "f":
                return
            group, leaf = os.path.split(name)
            # contacts/{shear,rolling}: the grain pairs'; grains/*_history/*: each grain's
            # springs with the bottom, the side wall and the projectile.
            if (group == "contacts" and leaf not in ("id_a", "id_b")) or group.endswith("_history"):
                obj[...] = 0.0
                cleared.append(name)
        f.visititems(visit)
    print(f"clear-histories: zeroed {', '.join(cleared) or 'nothing'}")


# ---- observables (projectile_probe.cpp, height_map.cpp) --------------------------------------------

def peak_of_moving_average(x, window):
    window = int(min(max(window, 1), max(len(x), 1)))
    if len(x) == 0:
        return 0.0
    c = np.concatenate([[0.0], np.cumsum(x)])
    return float(np.max((c[window:] - c[:-window]) / window))


def projectile_observables(t, y, vy, ay, speed, v_p, gravity, window_s):
    o = {}
    o["delta_mm"] = -y[-1] * 1e3  # surface at y = 0
    t_c = t[-1]
    k = np.nonzero((vy[:-1] < 0.0) & (vy[1:] >= 0.0))[0]
    if len(k):
        k = k[0]
        t_c = t[k] + (t[k + 1] - t[k]) * (-vy[k]) / (vy[k + 1] - vy[k])
    o["t_c_ms"] = t_c * 1e3
    target = y[0] - 0.9 * (y[0] - y[-1])
    k = np.nonzero(y <= target)[0]
    o["t_90_ms"] = (t[k[0]] if len(k) else t[-1]) * 1e3
    dt = (t[-1] - t[0]) / (len(t) - 1)
    o["a_peak_g"] = peak_of_moving_average(ay, round(window_s / dt)) / gravity
    o["rebound_mm"] = (y[-1] - np.min(y)) * 1e3
    del speed
    return o


def column_grid(radius, cell):
    n = int(math.ceil(2.0 * radius / cell))
    return {"cell": cell, "n": n, "origin": -0.5 * cell * n}


def surface_height_map(x, r, grid, max_radius):
    g = grid
    cx = np.floor((x[:, 0] - g["origin"]) / g["cell"]).astype(int)
    cz = np.floor((x[:, 2] - g["origin"]) / g["cell"]).astype(int)
    inside = (cx >= 0) & (cz >= 0) & (cx < g["n"]) & (cz < g["n"])
    top = np.full(g["n"] * g["n"], -np.inf)
    np.maximum.at(top, cz[inside] * g["n"] + cx[inside], x[inside, 1] + r[inside])
    centre = g["origin"] + (np.arange(g["n"]) + 0.5) * g["cell"]
    u, v = np.meshgrid(centre, centre)  # row-major over (z, x) as crater's
    top[np.isinf(top) | (u.ravel() ** 2 + v.ravel() ** 2 > max_radius**2)] = np.nan
    return top


def azimuthal_profile(initial, final, grid, cx, cz, max_radius):
    g = grid
    rings = int(math.ceil(max_radius / g["cell"]))
    centre = g["origin"] + (np.arange(g["n"]) + 0.5) * g["cell"]
    u, v = np.meshgrid(centre - cx, centre - cz)
    ring = (np.sqrt(u**2 + v**2) / g["cell"]).astype(int).ravel()
    ok = ~np.isnan(initial) & ~np.isnan(final) & (ring < rings)
    s = np.bincount(ring[ok], weights=(final - initial)[ok], minlength=rings)
    n = np.bincount(ring[ok], minlength=rings)
    keep = n > 0
    return (np.arange(rings)[keep] + 0.5) * g["cell"], s[keep] / n[keep]


def crater_diameters(radius, h, max_radius):
    zero = len(radius)
    d_0 = 0.0
    for k in range(1, len(radius)):
        if h[k - 1] < 0.0 and h[k] >= 0.0:
            d_0 = 2.0 * (radius[k - 1] + (radius[k] - radius[k - 1]) * (-h[k - 1]) / (h[k] - h[k - 1]))
            zero = k
            break
    if zero == len(radius):
        return 0.0, 0.0
    rim = zero
    for k in range(zero, len(radius)):
        if radius[k] > max_radius:
            break
        if h[k] > h[rim]:
            rim = k
    crest = radius[rim]
    if 0 < rim < len(radius) - 1:
        h0, h1, h2 = h[rim - 1], h[rim], h[rim + 1]
        curvature = h0 - 2.0 * h1 + h2
        if curvature < 0.0:
            shift = min(max(0.5 * (h0 - h2) / curvature, -0.5), 0.5)
            crest += shift * (radius[rim + 1] - radius[rim - 1]) / 2.0
    return 2.0 * crest, d_0


def curves(t, vy, ay):
    """V_y and a_y (1 ms boxcar, centred) at PROBE_TIMES."""
    dt = (t[-1] - t[0]) / (len(t) - 1)
    w = max(1, round(CURVE_WINDOW / dt))
    smooth = np.convolve(ay, np.ones(w) / w, mode="same")
    out = {}
    for p in PROBE_TIMES:
        tag = f"{p * 1e3:g}ms"
        out[f"V_y_{tag}_m_s"] = float(np.interp(p, t, vy)) if p <= t[-1] else float("nan")
        out[f"a_y_{tag}_g"] = float(np.interp(p, t, smooth)) / 9.81 if p <= t[-1] else float("nan")
    return out


def observables(rec, scene):
    """Every observable of one run from its record (both codes go through here)."""
    o = projectile_observables(rec["t"], rec["y_bottom"], rec["vy"], rec["ay"], rec["speed"],
                               scene["v_p"], scene["gravity"], scene["acceleration_window"])
    r = rec["radius"]
    d = 2.0 * r
    grid = column_grid(scene["container_radius"], 2.0 * float(np.mean(d)))
    max_radius = scene["container_radius"] - float(np.max(d))
    initial = surface_height_map(rec["x_initial"], r, grid, max_radius)
    final = surface_height_map(rec["x_final"], r, grid, max_radius)
    rad, h = azimuthal_profile(initial, final, grid, rec["x_p_final"][0], rec["x_p_final"][2], max_radius)
    d_c, d_0 = crater_diameters(rad, h, max_radius)
    o["D_c_mm"], o["D_0_mm"] = d_c * 1e3, d_0 * 1e3
    o.update(curves(rec["t"], rec["vy"], rec["ay"]))
    return o


# ---- reading the two codes' records ------------------------------------------------------------------

def scene_of(spec):
    gravity = float(field(field(spec, "numerics", {}), "gravity", 9.81))
    proj = field(spec, "projectile", {})
    v_p = float(field(proj, "impact_speed", 0.0) or 0.0) or math.sqrt(
        2.0 * gravity * float(field(proj, "drop_height", 0.1)))
    return {"gravity": gravity, "v_p": v_p, "r_p": 0.5 * float(field(proj, "diameter", 0.015)),
            "container_radius": 0.5 * float(field(field(spec, "container", {}), "diameter")),
            "acceleration_window": float(field(field(spec, "outputs", {}), "acceleration_window", 1e-4))}


def run_crater(solver, spec, bed, run, launch=()):
    """crater-solve with the scene `spec` (a dict, written to <run>.json) on `bed` into the
    directory `run` (replaced), its output in <run>.log; `launch` prefixes the command (mpirun)."""
    run = pathlib.Path(run)
    shutil.rmtree(run, ignore_errors=True)
    run.parent.mkdir(parents=True, exist_ok=True)
    spec_path = run.with_name(run.name + ".json")
    spec_path.write_text(json.dumps(spec, indent=1))
    with open(run.with_name(run.name + ".log"), "w") as log:
        subprocess.run([*launch, str(solver), "--spec", str(spec_path), "--out", str(run), "--bed", str(bed)],
                       stdout=log, stderr=subprocess.STDOUT, check=True,
                       env={**os.environ, "OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"})


def read_crater(run):
    with h5py.File(os.path.join(run, "result.h5"), "r") as f:
        spec = json.loads(f["parameters/spec_json"][()])
        pos = f["particles/bed/position/value"]
        x0, x1 = pos[0], pos[-1]  # the first frame is the bed at touch, the last the final one
        r = f["particles/bed/radius"][:]
        proj = f["observables/projectile"]
        t = proj["position/time"][:]
        xp = proj["position/value"][:]
        vp = proj["velocity/value"][:]
        ap = proj["acceleration/value"][:]
    with open(os.path.join(run, "summary.json")) as fh:
        summary = json.load(fh)
    r_p = 0.5 * float(summary["projectile_diameter_m"])
    return {"x_initial": x0, "x_final": x1, "radius": r, "t": t, "x_p_final": xp[-1],
            "y_bottom": xp[:, 1] - r_p, "vy": vp[:, 1], "ay": ap[:, 1],
            "speed": np.linalg.norm(vp, axis=1)}, summary, spec


def read_liggghts(run, bed_path):
    with open(os.path.join(run, "liggghts.json")) as f:
        meta = json.load(f)
    traj = np.loadtxt(os.path.join(run, "trajectory.txt"), comments="#", ndmin=2)
    dt = meta["time_step"]
    t = traj[:, 0] * dt
    # LIGGGHTS (x, y, z) is crater (x, -z, y) rotated: back to crater's frame.
    xp = np.stack([traj[:, 1], traj[:, 3], -traj[:, 2]], axis=1)
    vp = np.stack([traj[:, 4], traj[:, 6], -traj[:, 5]], axis=1)
    ay = traj[:, 7] / meta["projectile_mass"]
    bed = load_bed(bed_path)
    lines = open(os.path.join(run, "final.dump")).read().splitlines()
    start = next(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    cols = lines[start].split()[2:]
    data = np.loadtxt(lines[start + 1:], ndmin=2)
    c = {name: data[:, k] for k, name in enumerate(cols)}
    grains = c["type"] == 1
    ids = c["id"][grains].astype(int) - 1  # atom i+1 is the bed's i-th grain
    x1 = np.zeros_like(bed["position"])
    x1[ids] = np.stack([c["x"][grains], c["z"][grains], -c["y"][grains]], axis=1)
    order = np.argsort(bed["id"])
    return {"x_initial": bed["position"][order], "x_final": x1[order], "radius": bed["radius"][order],
            "t": t, "x_p_final": xp[-1], "y_bottom": xp[:, 1] - meta["projectile_radius"],
            "vy": vp[:, 1], "ay": ay, "speed": np.linalg.norm(vp, axis=1)}, meta


SUMMARY_KEYS = {"delta_mm": ("penetration_depth_m", 1e3), "D_c_mm": ("crater_diameter_m", 1e3),
                "D_0_mm": ("crater_diameter_zero_m", 1e3), "t_c_ms": ("stopping_time_s", 1e3),
                "t_90_ms": ("stopping_time_90_s", 1e3), "a_peak_g": ("peak_acceleration_g", 1.0)}


def summary_value(summary, key):
    name, scale = SUMMARY_KEYS[key]
    return float(summary.get(name, float("nan"))) * scale


def liggghts_row(run, bed):
    """The observables of one LIGGGHTS run, with its timing."""
    rec, _ = read_liggghts(run, bed)
    with open(os.path.join(run, "..", "spec.json")) as f:
        spec = json.load(f)
    o = observables(rec, scene_of(spec))
    timing = os.path.join(run, "time.json")
    if os.path.exists(timing):
        with open(timing) as f:
            o.update(json.load(f))
    o["steps"] = len(rec["t"])
    return o


def report(args):
    rows = []
    for run in args.crater:
        rec, summary, spec = read_crater(run)
        if summary.get("model", {}).get("bed_relaxed_to_model"):
            sys.exit(f"liggghts_compare: crater relaxed the bed of {run} with its own law before the "
                     "impact (the bed was settled with another law or moduli): it struck another "
                     "bed than LIGGGHTS did, so the two are not compared")
        o = observables(rec, scene_of(spec))
        if abs(summary["time_step_s"] / time_step(spec) - 1.0) > 1e-9:
            sys.exit(f"liggghts_compare: crater ran at dt = {summary['time_step_s']} s, not "
                     f"{time_step(spec)} s as LIGGGHTS did")
        o["wall_s"] = float(summary["wall_seconds"])  # the impact phase, as LIGGGHTS' Loop time
        o["cpu_s"] = float(summary["cpu_seconds"])
        o["steps"] = len(rec["t"])
        rows.append((f"crater {os.path.basename(os.path.normpath(run))}", o, summary))
    if args.liggghts_every_step:
        rows.append(("LIGGGHTS every-step", liggghts_row(args.liggghts_every_step, args.bed), None))
    o = liggghts_row(args.liggghts, args.bed)
    rows.append(("LIGGGHTS 3.8", o, None))  # the reference: last

    keys = ["delta_mm", "D_c_mm", "D_0_mm", "t_c_ms", "t_90_ms", "a_peak_g", "rebound_mm"]
    keys += [k for k in o if k.startswith("V_y_")] + [k for k in o if k.startswith("a_y_")]
    keys += ["steps", "wall_s", "cpu_s"]
    width = max(len(r[0]) for r in rows) + 2
    print("observable".ljust(16) + "".join(r[0].rjust(width) for r in rows)
          + "".join(f"{'Δ ' + r[0].split()[-1]:>{width}}" for r in rows[:-1]))
    for k in keys:
        vals = [r[1].get(k, float("nan")) for r in rows]
        line = k.ljust(16) + "".join(f"{v:>{width}.4g}" for v in vals)
        line += "".join(f"{v - vals[-1]:>{width}.4g}" for v in vals[:-1])  # crater − LIGGGHTS
        print(line)
    print("check of the transcription, crater's own summary.json (C++):")
    for name, _, summary in (r for r in rows if r[2] is not None):
        print(f"  {name}: " + ", ".join(f"{k} {summary_value(summary, k):.4g}" for k in SUMMARY_KEYS))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({name: o for name, o, _ in rows}, f, indent=1)


def crater_diff(args):
    """Two crater runs of one case (e.g. two engine versions on the same bed): each observable of
    both and b − a, through the same code as report."""
    values = []
    for run in (args.a, args.b):
        rec, _, spec = read_crater(run)
        values.append(observables(rec, scene_of(spec)))
    keys = [k for k in values[0] if k in values[1]]
    print("observable".ljust(16) + "a".rjust(14) + "b".rjust(14) + "b − a".rjust(14))
    for k in keys:
        print(k.ljust(16) + f"{values[0][k]:>14.6g}{values[1][k]:>14.6g}{values[1][k] - values[0][k]:>14.4g}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"a": values[0], "b": values[1]}, f, indent=1)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    s = sub.add_parser("spec")
    s.add_argument("--spec", required=True)
    s.add_argument("--out", required=True)
    s.add_argument("--rayleigh-fraction", type=float, default=0.0)
    s.add_argument("--height", type=float, default=0.0)
    s.add_argument("--impact-point", default="")
    s.add_argument("--max-time", type=float, default=0.04)
    t = sub.add_parser("steps")
    t.add_argument("--spec", required=True)
    b = sub.add_parser("check-bed")
    b.add_argument("--bed", required=True)
    b.add_argument("--spec", required=True)
    c = sub.add_parser("clear-histories")
    c.add_argument("--bed", required=True)
    c.add_argument("--out", required=True)
    r = sub.add_parser("report")
    r.add_argument("--crater", action="append", required=True)
    r.add_argument("--liggghts", required=True)
    r.add_argument("--liggghts-every-step", help="a LIGGGHTS run whose lists were built at every step")
    r.add_argument("--bed", required=True)
    r.add_argument("--json")
    d = sub.add_parser("crater-diff")
    d.add_argument("a")
    d.add_argument("b")
    d.add_argument("--json")
    args = parser.parse_args()
    {"spec": write_spec, "steps": print_steps, "check-bed": check_bed, "clear-histories": clear_histories,
     "report": report, "crater-diff": crater_diff}[args.command](args)


if __name__ == "__main__":
    main()
