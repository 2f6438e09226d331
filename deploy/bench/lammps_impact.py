"""The LAMMPS data files and the impact input written by bed_to_lammps.py (its helpers, kept
apart so that neither file grows past a screenful of topics)."""

import json
import os


def write_data(path, bed_path, x, v, w, r, density, box, projectile, atom_types=None):
    """atom_style sphere data file: the grains (type 1) and, if given, the projectile (type 2).

    atom_types: how many types to declare (LIGGGHTS gives the walls a material type of their
    own, 3, that no atom has); default 1 or 2."""
    n = len(r)
    atoms = n + (1 if projectile else 0)
    if atom_types is None:
        atom_types = 2 if projectile else 1
    with open(path, "w") as f:
        f.write(f"crater bed {os.path.basename(bed_path)}: {n} grains"
                f"{' and the projectile' if projectile else ''}, crater (x,y,z) -> (x,-z,y)\n\n")
        f.write(f"{atoms} atoms\n{atom_types} atom types\n\n")
        f.write(f"{box[0]:.12g} {box[1]:.12g} xlo xhi\n{box[2]:.12g} {box[3]:.12g} ylo yhi\n")
        f.write(f"{box[4]:.12g} {box[5]:.12g} zlo zhi\n\nAtoms # sphere\n\n")
        for i in range(n):  # id type diameter density x y z
            f.write(f"{i + 1} 1 {2 * r[i]:.17g} {density[i]:.17g} "
                    f"{x[i, 0]:.17g} {x[i, 1]:.17g} {x[i, 2]:.17g}\n")
        if projectile:
            c = projectile["centre"]
            f.write(f"{n + 1} 2 {2 * projectile['radius']:.17g} {projectile['density']:.17g} "
                    f"{c[0]:.17g} {c[1]:.17g} {c[2]:.17g}\n")
        f.write("\nVelocities\n\n")
        for i in range(n):  # id vx vy vz wx wy wz
            f.write(f"{i + 1} {v[i, 0]:.17g} {v[i, 1]:.17g} {v[i, 2]:.17g} "
                    f"{w[i, 0]:.17g} {w[i, 1]:.17g} {w[i, 2]:.17g}\n")
        if projectile:  # crater's -y is LAMMPS' -z
            f.write(f"{n + 1} 0 0 {-projectile['speed']:.17g} 0 0 0\n")



def impact_input(args, n, skin, gravity, time_step, radius, bottom, d_max, projectile, gg_args,
                 gp_args, gw_args, gp_derived):
    """crater-bench's impact phase in LAMMPS: two atom types, one contact law per type pair."""
    # The projectile is 10-25 grain diameters across: with one cutoff for everything LAMMPS'
    # bins and ghost shells would be sized by it. `neighbor multi` and `comm_modify mode multi`
    # (LAMMPS' own answer to polydisperse systems) size them per type; crater has the projectile
    # outside the grain list altogether (DESIGN.md). The columns are split as crater's are: in
    # the horizontal plane only (processors * * 1).
    return f"""# crater-bench's impact phase in LAMMPS (written by deploy/bench/bed_to_lammps.py).
# Bed {os.path.basename(args.bed)}: {n} grains and the projectile (atom {n + 1}, type 2, r_p =
# {projectile['radius']:.6g} m, V_p = {projectile['speed']:.6g} m/s). Run: lmp -in in.impact -var steps N
#   grain-projectile: {json.dumps(gp_derived)}
units           si
atom_style      sphere
boundary        f f f
processors      * * 1
read_data       impact.data
neighbor        {skin:.10g} multi
comm_modify     mode multi vel yes
neigh_modify    delay 0 every 1 check yes
pair_style      granular
pair_coeff      1 1 {gg_args}
pair_coeff      1 2 {gp_args}
pair_coeff      2 2 {gp_args}
fix             integrate all nve/sphere
fix             gravity all gravity {gravity:.10g} vector 0 0 -1
fix             bottom all wall/gran granular {gw_args} zplane {bottom:.17g} NULL
fix             side all wall/gran granular {gw_args} zcylinder {radius:.17g}
timestep        {time_step:.17g}
group           projectile type 2
variable        pz equal xcm(projectile,z)
variable        pvz equal vcm(projectile,z)
thermo_style    custom step atoms ke v_pz v_pvz
thermo_modify   norm no format float %.10g
thermo          ${{steps}}
run             ${{steps}}
"""
