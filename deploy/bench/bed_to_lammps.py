#!/usr/bin/python3
"""Turns a crater prepared bed into the same scene for LAMMPS' GRANULAR package.

  bed_to_lammps.py convert --bed BED.h5 --spec SCENE.json --out DIR
      writes DIR/bed.data (atom_style sphere), DIR/in.settle (the LAMMPS input of crater-bench's
      settling phase: the bed at rest under gravity in its container), DIR/impact.data and
      DIR/in.impact (crater-bench's impact phase: the same bed with the projectile as a second
      atom type, touching the highest grain's level above the spec's impact point, moving down at
      V_p) and DIR/reference.json (what the crater bed looks like, for the sanity check).
      --time-step DT uses crater's time step (crater-bench prints it) instead of the Rayleigh
      fraction of the smallest grain.
      --contacts-from SETTLED.h5: take the rolling stiffness's contact radius from another bed
      (for a bed without contacts, such as crater-insert's insertion).
      --pour: also write DIR/in.pour, bed preparation's settle in LAMMPS: fall for the column's
      free-fall time, then run until the kinetic energy (translational + rotational) is below
      bed.settle_energy_ratio x N m_mean g d_mean, checked every millisecond as crater does, or
      bed.max_settle_time has passed.
  bed_to_lammps.py check --out DIR [--dump final.dump]
      compares DIR/final.dump (written by in.settle after its run) with the crater bed: grains
      lost, displacement, largest overlap, kinetic energy; prints one line per quantity.

Frame: crater has y up; LAMMPS' wall/gran only knows a zcylinder, so crater (x, y, z) becomes
LAMMPS (x, -z, y), a proper rotation about x (vectors and spins transform alike).

The contact law is matched term by term to solver/crater/contact/*.hpp; README.md beside this
file says how and what cannot be matched.
"""

import argparse
import hashlib
import json
import math
import os
import sys

import h5py
import numpy as np

from lammps_impact import impact_input, write_data  # beside this file

# ---- the scene spec (protobuf JSON: snake_case or lowerCamel names) ----------------------------


def field(message, name, default=None):
    """Value of a proto3 field given in snake_case, accepting its lowerCamel JSON spelling."""
    if message is None:
        return default
    camel = name.split("_")[0] + "".join(w.capitalize() for w in name.split("_")[1:])
    for key in (name, camel):
        if key in message:
            return message[key]
    return default


# Defaults of proto/crater/v1/scene.proto, used when a field is absent.
DEFAULT_GRAIN = {"youngs_modulus": 1e8, "poisson_ratio": 0.3, "density": 2600.0}
DEFAULT_WALL = {"youngs_modulus": 2e11, "poisson_ratio": 0.3, "density": 7865.0}
DEFAULT_GG = {"restitution": 0.6, "friction": 0.52, "rolling_friction": 0.3}
DEFAULT_GW = {"restitution": 0.6, "friction": 0.5, "rolling_friction": 0.05}
DEFAULT_GP = {"restitution": 0.6, "friction": 0.5, "rolling_friction": 0.05}
DEFAULT_PROJECTILE = {"youngs_modulus": 2e10, "poisson_ratio": 0.3, "density": 7865.0}


def material(spec, which, defaults):
    m = field(field(spec, "materials", {}), which, {})
    return {k: float(field(m, k, v)) for k, v in defaults.items()}


def coefficients(spec, which, defaults):
    c = field(field(spec, "coefficients", {}), which, {})
    return {k: float(field(c, k, v)) for k, v in defaults.items()}


# ---- crater's contact constants (contact_parameters.hpp) ---------------------------------------


def effective_youngs(a, b):  # E_c = [(1-nu_i^2)/E_i + (1-nu_j^2)/E_j]^-1
    return 1.0 / sum((1.0 - m["poisson_ratio"] ** 2) / m["youngs_modulus"] for m in (a, b))


def effective_shear(a, b):  # G_c = [2(2-nu_i)(1+nu_i)/E_i + ...]^-1
    return 1.0 / sum(
        2.0 * (2.0 - m["poisson_ratio"]) * (1.0 + m["poisson_ratio"]) / m["youngs_modulus"]
        for m in (a, b))


def beta(restitution):
    log_e = math.log(restitution)
    return log_e / math.sqrt(log_e * log_e + math.pi * math.pi)


def tsuji_alpha(e):
    """LAMMPS' damping tsuji turns the restitution it is given into this prefactor."""
    return (1.2728 - 4.2783 * e + 11.087 * e**2 - 22.348 * e**3 + 27.467 * e**4
            - 18.022 * e**5 + 4.8218 * e**6)


def tsuji_input_for(alpha):
    """The 'restitution' to give LAMMPS so that its Tsuji prefactor equals alpha.

    LAMMPS: gamma_n = alpha sqrt(m_c k_n a), k_n = (4/3) E_c.  crater (LIGGGHTS' Hertz damping):
    gamma_n = -2 sqrt(5/6) beta sqrt(2 E_c a m_c).  They are the same function of a and m_c when
    alpha = -sqrt(5) beta; Tsuji's own polynomial alpha(e) is a different fit (for e = 0.6 it
    gives 0.253 instead of 0.359, i.e. a 0.70 rebound), so we invert it for the alpha we need.
    alpha(e) falls monotonically from 1.2728 at e = 0 to 3e-4 at e = 1.
    """
    if alpha > tsuji_alpha(0.0):
        sys.exit(f"bed_to_lammps: damping prefactor {alpha:.4f} is beyond LAMMPS' Tsuji range "
                 f"(restitution too low to match)")
    lo, hi = 0.0, 1.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if tsuji_alpha(mid) > alpha:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def rayleigh_time(radius, m):  # time_step.cpp
    shear = m["youngs_modulus"] / (2.0 * (1.0 + m["poisson_ratio"]))
    return (math.pi * radius * math.sqrt(m["density"] / shear)
            / (0.1631 * m["poisson_ratio"] + 0.8766))


# ---- the bed -------------------------------------------------------------------------------------


def bench_start_height(bed, r_p):
    """The projectile centre's height where crater-bench starts an impact (crater_bench.cpp): r_p
    above the bed's highest grain top anywhere, not only over the impact point."""
    return float(np.max(bed["position"][:, 1] + bed["radius"])) + r_p


def load_bed(path):
    with h5py.File(path, "r") as f:
        if f.attrs.get("format", b"") not in (b"crater prepared bed", "crater prepared bed"):
            sys.exit(f"bed_to_lammps: {path} is not a crater prepared bed")
        bed = {
            "id": f["grains/id"][:],
            "radius": f["grains/radius"][:],
            "mass": f["grains/mass"][:],
            "position": f["grains/position"][:],
            "velocity": f["grains/velocity"][:],
            "angular_velocity": f["grains/angular_velocity"][:],
            "contact_a": f["contacts/id_a"][:],
            "contact_b": f["contacts/id_b"][:],
            "container_diameter": float(f["container/diameter"][()]),
            "bottom": float(f["bottom_height"][()]),
        }
    return bed


def to_lammps(v):
    """crater (x, y, z), y up  ->  LAMMPS (x, -z, y), z up (a rotation, not a mirror)."""
    return np.stack([v[:, 0], -v[:, 2], v[:, 1]], axis=1)


def pair_contacts(bed):
    """r_c and overlap of the grain pairs the bed file lists as in contact (overlap > 0)."""
    index = {int(g): i for i, g in enumerate(bed["id"])}
    ia = np.array([index[int(g)] for g in bed["contact_a"]], dtype=np.int64)
    ib = np.array([index[int(g)] for g in bed["contact_b"]], dtype=np.int64)
    r, x = bed["radius"], bed["position"]
    overlap = r[ia] + r[ib] - np.linalg.norm(x[ia] - x[ib], axis=1)
    r_c = r[ia] * r[ib] / (r[ia] + r[ib])
    touching = overlap > 0.0
    return r_c[touching], overlap[touching]


def wall_contacts(bed):
    """r_c (= r) and overlap of grain-bottom and grain-side contacts (container_walls.hpp)."""
    r, x = bed["radius"], bed["position"]
    bottom = r - (x[:, 1] - bed["bottom"])
    side = r - (0.5 * bed["container_diameter"] - np.hypot(x[:, 0], x[:, 2]))
    overlap = np.concatenate([bottom, side])
    radius = np.concatenate([r, r])
    return radius[overlap > 0.0], overlap[overlap > 0.0]


def kinetic_energy(mass, radius, velocity, spin):
    inertia = 0.4 * mass * radius**2
    return (0.5 * float(np.sum(mass * np.sum(velocity**2, axis=1))),
            0.5 * float(np.sum(inertia * np.sum(spin**2, axis=1))))


# ---- the LAMMPS model ---------------------------------------------------------------------------


def contact_model(grain, other, coeff, friction, r_c, overlap, wall):
    """LAMMPS granular keywords reproducing crater's law for one kind of contact.

    Returns the argument string and a dict of what was derived (for the input's comments).
    """
    e_c = effective_youngs(grain, other)
    g_c = effective_shear(grain, other)
    b = beta(coeff["restitution"])
    alpha = -math.sqrt(5.0) * b
    nu = grain["poisson_ratio"]
    # hertz/material E nu: pair_coeff uses k_n = (4/3) E/(2(1-nu^2)) (both bodies of material
    # E, nu); Debian's fix wall/gran (29 Sep 2021) uses k_n = (4/3) E/(2(1-nu)) (measured: a grain
    # resting on the wall). Either way we give the E for which k_n = (4/3) E_c.
    youngs_in = 2.0 * (1.0 - nu) * e_c if wall else 2.0 * (1.0 - nu * nu) * e_c
    # mindlin k_t: an explicit 8 G_c (k_t a is applied). The pair's NULL gives the same value,
    # the wall's NULL does not, so we never use NULL.
    k_t = 8.0 * g_c
    # LAMMPS sets gamma_t = x gamma_n; crater has gamma_t/gamma_n = sqrt(8 G_c / (2 E_c)).
    x_gamma_t = math.sqrt(4.0 * g_c / e_c)
    # Rolling: crater's EPSD2 torque -k_r dtheta, k_r = 2.25 mu_r^2 r_c^2 kappa_n,
    # kappa_n = (4/3) E_c sqrt(r_c delta), capped at mu_r r_c F_n. LAMMPS' sds applies
    # r_c * (-k_roll * r_c dtheta), capped at r_c mu_roll F_n: so mu_roll = mu_r and
    # k_roll = 2.25 mu_r^2 kappa_n, a constant in LAMMPS: we take kappa_n at the median
    # contact radius a = sqrt(r_c delta) of this kind of contact in the bed.
    a = float(np.median(np.sqrt(r_c * overlap))) if len(r_c) else 0.0
    mu_r = coeff["rolling_friction"]
    if mu_r > 0.0 and a == 0.0:
        sys.exit("bed_to_lammps: the bed has no contact of this kind to set the rolling stiffness from")
    k_roll = 2.25 * mu_r**2 * (4.0 / 3.0) * e_c * a
    args = (f"hertz/material {youngs_in:.10g} {tsuji_input_for(alpha):.10g} {nu:.10g} "
            f"damping tsuji "
            f"tangential mindlin {k_t:.10g} {x_gamma_t:.10g} {friction:.10g}")
    if mu_r > 0.0:
        args += f" rolling sds {k_roll:.10g} 0 {mu_r:.10g}"
    derived = {"E_c": e_c, "G_c": g_c, "beta": b, "tsuji_alpha": alpha,
               "tsuji_input": tsuji_input_for(alpha), "E_input": youngs_in, "k_t": k_t,
               "gamma_t_over_gamma_n": x_gamma_t, "friction": friction,
               "median_contact_radius": a, "contacts": int(len(r_c)),
               "k_roll": k_roll, "rolling_friction": mu_r}
    return args, derived


def convert(args):
    with open(args.spec) as f:
        spec = json.load(f)
    bed = load_bed(args.bed)
    contacts_bed = load_bed(args.contacts_from) if args.contacts_from else bed
    os.makedirs(args.out, exist_ok=True)

    grain = material(spec, "grain", DEFAULT_GRAIN)
    wall = material(spec, "wall", DEFAULT_WALL)
    gg = coefficients(spec, "grain_grain", DEFAULT_GG)
    gw = coefficients(spec, "grain_wall", DEFAULT_GW)
    numerics = field(spec, "numerics", {})
    # crater-bench's settling phase runs with the settling friction between grains.
    settling_friction = float(field(field(spec, "bed", {}), "settling_friction", gg["friction"]))

    diameters = [float(field(c, "diameter")) for c in field(spec, "size_distribution", [])]
    d_min, d_max = min(diameters), max(diameters)
    time_step = args.time_step or float(field(numerics, "time_step", 0.0) or 0.0)
    if time_step <= 0.0:
        time_step = float(field(numerics, "rayleigh_fraction", 0.1)) * rayleigh_time(0.5 * d_min, grain)
    skin = float(field(numerics, "skin_fraction", 0.1)) * d_max
    gravity = float(field(numerics, "gravity", 9.81))

    r_c, overlap = pair_contacts(contacts_bed)
    gg_args, gg_derived = contact_model(grain, grain, gg, settling_friction, r_c, overlap, False)
    w_rc, w_overlap = wall_contacts(contacts_bed)
    gw_args, gw_derived = contact_model(grain, wall, gw, gw["friction"], w_rc, w_overlap, True)
    # The impact phase runs with the scene's grain friction. The bed has no grain-projectile
    # contact to take the rolling stiffness's contact radius from: the grain-wall contacts'
    # (a grain on a much stiffer body too) stand in; it changes no cost.
    gg_impact_args, _ = contact_model(grain, grain, gg, gg["friction"], r_c, overlap, False)
    gp = coefficients(spec, "grain_projectile", DEFAULT_GP)
    gp_args, gp_derived = contact_model(grain, material(spec, "projectile", DEFAULT_PROJECTILE), gp,
                                        gp["friction"], w_rc, w_overlap, False)

    n = len(bed["id"])
    x = to_lammps(bed["position"])
    v = to_lammps(bed["velocity"])
    w = to_lammps(bed["angular_velocity"])
    r = bed["radius"]
    density = bed["mass"] / (4.0 / 3.0 * math.pi * r**3)  # LAMMPS' mass is then crater's mass
    radius = 0.5 * bed["container_diameter"]
    margin = 2.0 * d_max
    box = (-radius - margin, radius + margin, -radius - margin, radius + margin,
           bed["bottom"] - margin, float(np.max(x[:, 2] + r)) + 10.0 * d_max)

    write_data(os.path.join(args.out, "bed.data"), args.bed, x, v, w, r, density, box, None)
    # The impact: crater-bench puts the projectile's centre r_p above the highest grain top,
    # over the impact point, moving down at V_p without spin (crater_bench.cpp).
    proj = field(spec, "projectile", {})
    proj_mat = material(spec, "projectile", DEFAULT_PROJECTILE)
    r_p = 0.5 * float(field(proj, "diameter", 0.015))
    v_p = float(field(proj, "impact_speed", 0.0) or 0.0)
    if v_p <= 0.0:
        v_p = math.sqrt(2.0 * gravity * float(field(proj, "drop_height", 0.1)))
    point = field(proj, "impact_point", {})
    crater_centre = np.array([[float(field(point, "x", 0.0)), bench_start_height(bed, r_p),
                               float(field(point, "z", 0.0))]])
    centre = to_lammps(crater_centre)[0]
    projectile = {"centre": centre, "radius": r_p, "density": proj_mat["density"], "speed": v_p}
    impact_box = box[:5] + (max(box[5], centre[2] + r_p + 2.0 * d_max),)
    write_data(os.path.join(args.out, "impact.data"), args.bed, x, v, w, r, density, impact_box,
               projectile)
    settle = f"""# crater-bench's settling phase in LAMMPS (written by deploy/bench/bed_to_lammps.py).
# Bed {os.path.basename(args.bed)}: {n} grains. Run: lmp -in in.settle -var steps N
# Derived constants (crater's law, contact_parameters.hpp):
#   grain-grain: {json.dumps(gg_derived)}
#   grain-wall:  {json.dumps(gw_derived)}
units           si
atom_style      sphere
boundary        f f f
comm_modify     vel yes
read_data       bed.data
# crater: skin = skin_fraction x largest diameter, rebuild when a grain moved half a skin.
neighbor        {skin:.10g} bin
neigh_modify    delay 0 every 1 check yes
pair_style      granular
pair_coeff      * * {gg_args}
fix             integrate all nve/sphere
fix             gravity all gravity {gravity:.10g} vector 0 0 -1
fix             bottom all wall/gran granular {gw_args} zplane {bed["bottom"]:.17g} NULL
fix             side all wall/gran granular {gw_args} zcylinder {radius:.17g}
timestep        {time_step:.17g}
# Sanity output at the first and last step only (cheap): kinetic energies, fastest grain,
# centre of mass height.
compute         rke all erotate/sphere
variable        speed atom sqrt(vx*vx+vy*vy+vz*vz)
compute         vmax all reduce max v_speed
variable        comz equal xcm(all,z)
thermo_style    custom step atoms ke c_rke c_vmax v_comz
thermo_modify   norm no format float %.10g
"""
    run_settle = """thermo          ${steps}
run             ${steps}
"""
    final_dump = """# The final state, for bed_to_lammps.py check (after the timed loop). -var dump NAME renames it.
variable        dump index final.dump
write_dump      all custom ${dump} id x y z radius vx vy vz modify sort id
"""
    with open(os.path.join(args.out, "in.settle"), "w") as f:
        f.write(settle + run_settle + final_dump)
    if args.pour:
        with open(os.path.join(args.out, "in.pour"), "w") as f:
            f.write(settle.replace("crater-bench's settling phase", "bed preparation's settle")
                    + pour_section(spec, bed, time_step, gravity) + final_dump)

    with open(os.path.join(args.out, "in.impact"), "w") as f:
        f.write(impact_input(args, n, skin, gravity, time_step, radius, bed["bottom"], d_max,
                             projectile, gg_impact_args, gp_args, gw_args, gp_derived))

    ke, rke = kinetic_energy(bed["mass"], r, bed["velocity"], bed["angular_velocity"])
    reference = {
        "bed": os.path.relpath(args.bed, args.out),  # relative: the cache may move
        "bed_sha256": hashlib.sha256(open(args.bed, "rb").read()).hexdigest(),
        "grains": n, "time_step": time_step, "skin": skin, "gravity": gravity,
        "kinetic_energy": ke, "rotational_energy": rke,
        "max_speed": float(np.max(np.linalg.norm(bed["velocity"], axis=1))),
        "com_height": float(np.sum(bed["mass"] * x[:, 2]) / np.sum(bed["mass"])),
        "max_pair_overlap": float(np.max(overlap)) if len(overlap) else 0.0,
        "max_wall_overlap": float(np.max(w_overlap)) if len(w_overlap) else 0.0,
        "d_min": d_min, "d_max": d_max,
        "grain_grain": gg_derived, "grain_wall": gw_derived,
    }
    with open(os.path.join(args.out, "reference.json"), "w") as f:
        json.dump(reference, f, indent=1)
    print(f"bed_to_lammps: {n} grains, dt = {time_step:.4g} s, skin = {skin:.4g} m, "
          f"k_roll gg = {gg_derived['k_roll']:.4g} N/m, gw = {gw_derived['k_roll']:.4g} N/m, "
          f"Tsuji input {gg_derived['tsuji_input']:.4f} for restitution {gg['restitution']}")


def pour_section(spec, bed, time_step, gravity):
    """The run of in.pour: bed_preparation.cpp's run_until_calm with the same numbers."""
    settings = field(spec, "bed", {})
    ratio = float(field(settings, "settle_energy_ratio", 1e-4))
    max_time = float(field(settings, "max_settle_time", 2.0))
    r, m = bed["radius"], bed["mass"]
    threshold = ratio * float(np.mean(m)) * gravity * float(np.mean(2.0 * r)) * len(r)
    height = float(np.max(bed["position"][:, 1] + r) - bed["bottom"])
    fall_steps = round(math.sqrt(2.0 * height / gravity) / time_step)
    every = max(1, round(1e-3 / time_step))
    max_steps = round(max_time / time_step) - fall_steps
    return f"""# Fall for the column's free-fall time, then until calm (kinetic energy < {threshold:.6g} J).
variable        energy equal ke+c_rke
thermo          {50 * every}
run             {fall_steps}
fix             calm all halt {every} v_energy < {threshold:.10g} error continue
run             {max_steps}
print           "pour: calm after $(step) steps, t = $(step*dt) s"
"""


# ---- the sanity check ---------------------------------------------------------------------------


def read_dump(path):
    with open(path) as f:
        lines = f.readlines()
    start = next(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    columns = lines[start].split()[2:]
    data = np.loadtxt(lines[start + 1:], ndmin=2)
    return {c: data[:, k] for k, c in enumerate(columns)}


def max_pair_overlap(x, r):
    from scipy.spatial import cKDTree  # Debian's python3-scipy
    pairs = cKDTree(x).query_pairs(2.0 * float(np.max(r)), output_type="ndarray")
    if len(pairs) == 0:
        return 0.0
    d = np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1)
    return float(np.max(r[pairs[:, 0]] + r[pairs[:, 1]] - d))


def check(args):
    with open(os.path.join(args.out, "reference.json")) as f:
        ref = json.load(f)
    bed = load_bed(os.path.join(args.out, ref["bed"]))
    dump = read_dump(os.path.join(args.out, args.dump))
    x0 = to_lammps(bed["position"])
    order = dump["id"].astype(np.int64) - 1
    x1 = np.zeros_like(x0)
    x1[order] = np.stack([dump["x"], dump["y"], dump["z"]], axis=1)
    moved = np.linalg.norm(x1 - x0, axis=1)
    r = bed["radius"]
    v1 = np.zeros_like(x0)
    v1[order] = np.stack([dump["vx"], dump["vy"], dump["vz"]], axis=1)
    ke1 = 0.5 * float(np.sum(bed["mass"] * np.sum(v1**2, axis=1)))
    weight_scale = float(np.sum(bed["mass"])) * ref["gravity"] * ref["d_min"]  # M g d_min
    print(f"  grains: crater bed {ref['grains']}, LAMMPS after the run {len(order)}")
    print(f"  grain displacement over the run: mean {np.mean(moved) / ref['d_min']:.2e} d_min, "
          f"max {np.max(moved) / ref['d_min']:.2e} d_min")
    print(f"  largest grain-grain overlap: crater bed {ref['max_pair_overlap'] / ref['d_min']:.2e} d_min, "
          f"LAMMPS end {max_pair_overlap(x1, r) / ref['d_min']:.2e} d_min")
    print(f"  translational kinetic energy / (M g d_min): crater bed {ref['kinetic_energy'] / weight_scale:.2e}, "
          f"LAMMPS end {ke1 / weight_scale:.2e}")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    c = sub.add_parser("convert")
    c.add_argument("--bed", required=True)
    c.add_argument("--spec", required=True)
    c.add_argument("--out", required=True)
    c.add_argument("--contacts-from", help="bed whose contacts set the rolling stiffness")
    c.add_argument("--pour", action="store_true", help="also write in.pour (settle until calm)")
    c.add_argument("--time-step", type=float, default=0.0,
                   help="crater's time step (s); default: rayleigh_fraction x T_R of the smallest grain")
    k = sub.add_parser("check")
    k.add_argument("--out", required=True)
    k.add_argument("--dump", default="final.dump", help="LAMMPS dump in --out (default final.dump)")
    args = parser.parse_args()
    convert(args) if args.command == "convert" else check(args)


if __name__ == "__main__":
    main()
