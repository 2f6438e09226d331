#!/usr/bin/python3
"""Turns a crater prepared bed and impact scene into the same impact for LIGGGHTS 3.8 (the
paper's engine), whose granular law crater's default follows term by term.

  bed_to_liggghts.py --bed BED.h5 --spec SCENE.json --out DIR --time-step DT --steps N
                     [--neighbor bin|multi] [--bin-size B] [--trajectory-every K] [--bench-start]
      writes DIR/impact.data (atom_style granular: the grains as atom type 1, the projectile
      as type 2; type 3 is the walls' material), DIR/in.impact and DIR/liggghts.json (what was
      written, for liggghts_compare.py). The projectile touches the bed above the spec's impact
      point exactly as crater-solve places it (impact_run.cpp's touch_height) and moves down
      at V_p. The run writes the projectile's state every K steps (default every step) to
      DIR/trajectory.txt and every grain's final position to DIR/final.dump.

The law needs no translation: LIGGGHTS takes the materials and the coefficients per pair of
types, and derives E_c, G_c, β, κ_n, κ_t, γ_n, γ_t and the epsd2 rolling stiffness as crater
does (solver/crater/contact/*.hpp). Scene parsing, the bed reader and the frame (crater (x, y, z)
→ (x, −z, y): LIGGGHTS' primitive cylinder is a zcylinder) are bed_to_lammps.py's.
"""

import argparse
import json
import math
import os

import numpy as np

from bed_to_lammps import (DEFAULT_GG, DEFAULT_GP, DEFAULT_GRAIN, DEFAULT_GW, DEFAULT_PROJECTILE,
                           DEFAULT_WALL, bench_start_height, coefficients, field, load_bed, material,
                           to_lammps)
from lammps_impact import write_data

GRAIN, PROJECTILE, WALL = 1, 2, 3  # atom types; WALL is only a material type of the walls


def touch_height(position, radius, r_p, cx, cz):
    """The projectile centre's height touching the highest grain under it (impact_run.cpp)."""
    du, dv = position[:, 0] - cx, position[:, 2] - cz
    reach = r_p + radius
    axial_sq = du * du + dv * dv
    under = axial_sq < reach * reach
    return float(np.max(position[under, 1] + np.sqrt(reach[under] ** 2 - axial_sq[under])))


def impact_speed(spec, gravity):
    proj = field(spec, "projectile", {})
    v_p = float(field(proj, "impact_speed", 0.0) or 0.0)
    return v_p if v_p > 0.0 else math.sqrt(2.0 * gravity * float(field(proj, "drop_height", 0.1)))


def per_pair(values):
    """LIGGGHTS' peratomtypepair matrix (row-major, 3 x 3) from {(i, j): value}."""
    return " ".join(f"{values[tuple(sorted((i, j)))]:.10g}" for i in (1, 2, 3) for j in (1, 2, 3))


def rolling_form_properties(rolling, law):
    """The properties LIGGGHTS' rolling model reads beyond μ_r (rolling_model_epsd.h,
    rolling_model_epsd3.h): η_r (coeffRollVisc, one value for every pair as crater's
    contact_law.rolling_viscous_damping) for epsd and epsd3, and epsd3's k_s
    (contact_law.rolling_stiffness_factor; LIGGGHTS 3.8 reads it as rollingStiffness, its manual
    says coeffRollingStiffness); none for epsd2 and none."""
    lines = []
    if rolling in ("epsd", "epsd3"):
        eta = float(field(law, "rolling_viscous_damping", 0.0) or 0.0)
        lines.append("fix             m6 all property/global coefficientRollingViscousDamping "
                     f"peratomtypepair 3 {' '.join([f'{eta:.10g}'] * 9)}")
    if rolling == "epsd3":
        k_s = float(field(law, "rolling_stiffness_factor", 2.25) or 2.25)
        lines.append(f"fix             m7 all property/global rollingStiffness scalar {k_s:.10g}")
    return "".join(line + "\n" for line in lines)


def liggghts_input(spec, n, box_note, time_step, steps, skin, neighbor, bin_size, every, bottom,
                   radius, gravity, rolling, every_step=False):
    grain = material(spec, "grain", DEFAULT_GRAIN)
    proj = material(spec, "projectile", DEFAULT_PROJECTILE)
    wall = material(spec, "wall", DEFAULT_WALL)
    # model.stiffness_scale multiplies the grain and projectile moduli, not the wall's
    # (docs/model.md, "The knobs").
    scale = float(field(field(spec, "model", {}), "stiffness_scale", 1.0) or 1.0)
    grain["youngs_modulus"] *= scale
    proj["youngs_modulus"] *= scale
    gg = coefficients(spec, "grain_grain", DEFAULT_GG)
    gp = coefficients(spec, "grain_projectile", DEFAULT_GP)
    gw = coefficients(spec, "grain_wall", DEFAULT_GW)
    # Pairs that never touch in this scene (projectile-projectile, projectile-wall) take the
    # grain-projectile values: LIGGGHTS wants the whole matrix.
    pairs = {(1, 1): gg, (1, 2): gp, (1, 3): gw, (2, 2): gp, (2, 3): gp, (3, 3): gw}
    coeff = {k: {p: c[k] for p, c in pairs.items()} for k in ("restitution", "friction", "rolling_friction")}
    models = "model hertz tangential history" + (f" rolling_friction {rolling}" if rolling != "none" else "")
    rolling_properties = rolling_form_properties(rolling, field(spec, "contact_law", {}))
    p = n + 1
    binsize = f" binsize {bin_size:.10g}" if bin_size else ""
    # LIGGGHTS 3.8 keeps a parted pair's springs until its next list build (docs/model.md, "Where
    # the states part"); built at every step, it releases them at once, as crater does.
    check, check_note = ("no", "Lists built at every step: a parted pair's springs released at once.") \
        if every_step else ("yes", "A parted pair keeps its springs until the next list build.")
    return f"""# crater's impact in LIGGGHTS (written by deploy/bench/bed_to_liggghts.py).
# {box_note}
# Run: liggghts -in in.impact
atom_style      granular
atom_modify     map array
boundary        f f f
newton          off
communicate     single vel yes
units           si
# LIGGGHTS refuses E > 1e9 Pa without this (the steel projectile and walls).
hard_particles  yes
read_data       impact.data
# crater: skin = skin_fraction x largest grain diameter, rebuild when a grain moved half a skin.
# {check_note}
neighbor        {skin:.10g} {neighbor}
neigh_modify    delay 0 every 1 check {check}{binsize}
fix             m1 all property/global youngsModulus peratomtype {grain['youngs_modulus']:.10g} {proj['youngs_modulus']:.10g} {wall['youngs_modulus']:.10g}
fix             m2 all property/global poissonsRatio peratomtype {grain['poisson_ratio']:.10g} {proj['poisson_ratio']:.10g} {wall['poisson_ratio']:.10g}
fix             m3 all property/global coefficientRestitution peratomtypepair 3 {per_pair(coeff['restitution'])}
fix             m4 all property/global coefficientFriction peratomtypepair 3 {per_pair(coeff['friction'])}
fix             m5 all property/global coefficientRollingFriction peratomtypepair 3 {per_pair(coeff['rolling_friction'])}
{rolling_properties}pair_style      gran {models}
pair_coeff      * *
fix             bottom all wall/gran {models} primitive type {WALL} zplane {bottom:.17g}
fix             side all wall/gran {models} primitive type {WALL} zcylinder {radius:.17g} 0 0
fix             integrate all nve/sphere
fix             gravity all gravity {gravity:.10g} vector 0 0 -1
timestep        {time_step:.17g}
# The projectile (atom {p}) every {every} step(s): LIGGGHTS z is crater's y. f includes gravity.
variable        s equal step
variable        px equal x[{p}]
variable        py equal y[{p}]
variable        pz equal z[{p}]
variable        vx equal vx[{p}]
variable        vy equal vy[{p}]
variable        vz equal vz[{p}]
variable        fz equal fz[{p}]
fix             trajectory all print {every} "${{s}} ${{px}} ${{py}} ${{pz}} ${{vx}} ${{vy}} ${{vz}} ${{fz}}" file trajectory.txt screen no title "# step x y z vx vy vz fz"
thermo          {max(1, steps // 10)}
thermo_style    custom step atoms ke cpu
run             {steps}
unfix           trajectory
write_dump      all custom final.dump id type x y z radius
"""


def convert(args):
    with open(args.spec) as f:
        spec = json.load(f)
    bed = load_bed(args.bed)
    os.makedirs(args.out, exist_ok=True)
    gravity = float(field(field(spec, "numerics", {}), "gravity", 9.81))
    proj = field(spec, "projectile", {})
    proj_mat = material(spec, "projectile", DEFAULT_PROJECTILE)
    r_p = 0.5 * float(field(proj, "diameter", 0.015))
    point = field(proj, "impact_point", {})
    cx, cz = float(field(point, "x", 0.0)), float(field(point, "z", 0.0))
    r = bed["radius"]
    # --bench-start: where crater-bench starts it, for speed runs beside crater-bench.
    start = bench_start_height(bed, r_p) if args.bench_start else touch_height(bed["position"], r, r_p, cx, cz)
    centre = np.array([[cx, start, cz]])
    v_p = impact_speed(spec, gravity)
    projectile = {"centre": to_lammps(centre)[0], "radius": r_p, "density": proj_mat["density"],
                  "speed": v_p}

    diameters = [float(field(c, "diameter")) for c in field(spec, "size_distribution", [])]
    d_max = max(diameters)
    skin = float(field(field(spec, "numerics", {}), "skin_fraction", 0.1)) * d_max
    x = to_lammps(bed["position"])
    density = bed["mass"] / (4.0 / 3.0 * math.pi * r**3)  # LIGGGHTS' mass is then crater's mass
    radius = 0.5 * bed["container_diameter"]
    margin = 2.0 * d_max
    top = max(float(np.max(x[:, 2] + r)), projectile["centre"][2] + r_p)
    box = (-radius - margin, radius + margin, -radius - margin, radius + margin,
           bed["bottom"] - margin, top + 10.0 * d_max)
    write_data(os.path.join(args.out, "impact.data"), args.bed, x, to_lammps(bed["velocity"]),
               to_lammps(bed["angular_velocity"]), r, density, box, projectile, atom_types=3)
    law = field(spec, "contact_law", {})
    rolling = field(law, "rolling", "epsd2") or "epsd2"
    n = len(r)
    note = f"Bed {os.path.basename(args.bed)}: {n} grains and the projectile (atom {n + 1})."
    with open(os.path.join(args.out, "in.impact"), "w") as f:
        f.write(liggghts_input(spec, n, note, args.time_step, args.steps, skin, args.neighbor,
                               args.bin_size, args.trajectory_every, bed["bottom"], radius,
                               gravity, rolling, args.rebuild_every_step))
    with open(os.path.join(args.out, "liggghts.json"), "w") as f:
        json.dump({"grains": n, "projectile_atom": n + 1, "time_step": args.time_step,
                   "steps": args.steps, "impact_speed": v_p, "projectile_radius": r_p,
                   "projectile_mass": proj_mat["density"] * 4.0 / 3.0 * math.pi * r_p**3,
                   "impact_point": [cx, cz], "skin": skin, "neighbor": args.neighbor,
                   "bin_size": args.bin_size, "rolling": rolling}, f, indent=1)
    print(f"bed_to_liggghts: {n} grains, V_p = {v_p:.4g} m/s, dt = {args.time_step:.4g} s, "
          f"{args.steps} steps, neighbor {skin:.3g} {args.neighbor}")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--bed", required=True)
    parser.add_argument("--spec", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--time-step", type=float, required=True, help="crater's time step (s)")
    parser.add_argument("--steps", type=int, required=True)
    parser.add_argument("--neighbor", choices=("bin", "multi"), default="bin")
    parser.add_argument("--bin-size", type=float, default=0.0, help="neigh_modify binsize (m)")
    parser.add_argument("--trajectory-every", type=int, default=1)
    parser.add_argument("--rebuild-every-step", action="store_true",
                        help="build the lists at every step (neigh_modify check no)")
    parser.add_argument("--bench-start", action="store_true",
                        help="the projectile above the highest grain top anywhere, as crater-bench starts it")
    convert(parser.parse_args())


if __name__ == "__main__":
    main()
