#!/usr/bin/python3
"""Writes the grain-size ladder's scenes (issues 29, 30): the paper's bed (deploy/scenes/paper.json,
Table I) with every grain k times larger and k³ times fewer, for k = 2, 1.5 and 1, at the two
packings of the paper (φ = 0.554 and 0.632), each a copy of the k = 3 recipe scene
(deploy/scenes/paper_k3_phi554.json, paper_k3_phi632.json: the settling friction that gives that φ
at k = 3, rayleigh_fraction 0.25) with the size distribution changed and the bed prepared at
bed.rayleigh_fraction 0.4 (the impact stays at 0.25) and calm at bed.settle_energy_ratio 10⁻³
instead of 10⁻⁴: at k = 3, paired on seeds 1-4 with an impact at h = 0.1 m on every bed, the
same φ (−0.0004 ± 0.0004) and the same impact (δ, D_c, t_90, a_y,peak each within 1.3 se of the
recipe's, and well inside its bed-to-bed sd) in 0.49 of the steps (docs/performance.md, "A
paper-scale bed"); and relaxes 0.005 s instead of 0.01 (before and after the trim): the same φ
and impact again (each within 2.2 se of the 0.01 s relaxation's) for 11 % less CPU. At k = 1 it
is what brings the bed near the hour. Whether the k = 3
settling friction still gives the same φ at finer grains is what the ladder's beds measure
(docs/validation/paper_packings.md); a rung whose φ misses gets its own friction here.

  deploy/ladder/make_scenes.py            writes deploy/scenes/paper_k{2,1.5,1}_phi{554,632}.json
  deploy/ladder/make_scenes.py --check    fails if a written scene differs from what it would write
"""
import json
import pathlib

from generated_files import write_or_check

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENES = ROOT / "deploy" / "scenes"
RUNGS = (2, 1.5, 1)
PACKINGS = ("554", "632")
BED_RAYLEIGH_FRACTION = 0.4
# The bed's calm criterion (mean kinetic energy per grain / m̄ g d̄): at 10⁻³ it holds by the time
# the column's free fall ends (the settle's lower bound), so the bound decides.
BED_SETTLE_ENERGY_RATIO = 1e-3
BED_RELAX_TIME = 0.005  # s, each of the two relaxations (at the grains' own friction, and after the trim)


def label(k):
    return f"{k:g}"


def scaled_sizes(paper, k):
    """Table I's classes with diameters × k and counts / k³ (rounded; k = 1 is Table I itself)."""
    return [{"diameter": round(c["diameter"] * k, 10), "count": round(c["count"] / k**3)}
            for c in paper["size_distribution"]]


def rung_scene(recipe, paper, k, packing):
    scene = json.loads(json.dumps(recipe))
    scene["size_distribution"] = scaled_sizes(paper, k)
    scene["bed"]["rayleigh_fraction"] = BED_RAYLEIGH_FRACTION
    scene["bed"]["settle_energy_ratio"] = BED_SETTLE_ENERGY_RATIO
    scene["bed"]["relax_time"] = BED_RELAX_TIME
    grains = sum(c["count"] for c in scene["size_distribution"])
    d_mean = 1e-3 * k
    scene["name"] = (f"paper_k{label(k)} at phi = 0.{packing} (ladder rung): Table I grains x {k:g} "
                     f"({grains} grains, d = {0.6 * k:g}-{1.4 * k:g} mm, D_p/d = "
                     f"{scene['projectile']['diameter'] / d_mean:.3g}), paper_k3_phi{packing}'s recipe, "
                     f"bed at {BED_RAYLEIGH_FRACTION} T_R, calm at {BED_SETTLE_ENERGY_RATIO:g}, "
                     f"relaxed {BED_RELAX_TIME:g} s")
    return scene


def main():
    paper = json.loads((SCENES / "paper.json").read_text())
    files = {}
    for packing in PACKINGS:
        recipe = json.loads((SCENES / f"paper_k3_phi{packing}.json").read_text())
        for k in RUNGS:
            scene = rung_scene(recipe, paper, k, packing)
            files[SCENES / f"paper_k{label(k)}_phi{packing}.json"] = json.dumps(scene, indent=1) + "\n"
    write_or_check(files, "ladder scenes", "deploy/ladder/make_scenes.py")


if __name__ == "__main__":
    main()
