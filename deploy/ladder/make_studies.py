#!/usr/bin/python3
"""Writes the grain-size ladder's study files (issue 30) into deploy/studies/ from the ladder's
scenes (deploy/ladder/make_scenes.py): at every rung k = 2, 1.5 and 1 the paper's two end
packings (φ = 0.554 and 0.632, by the settling friction) at drop heights 0.01, 0.1 and 1 m, on
3 independent beds (seeds 1-3) at k ≥ 1.5 and 2 at k = 1, each struck on the axis and, at k ≥ 1.5,
6 mm off it too (the k = 3 study's design, deploy/validation/make_studies.py). The impacts run at
the studies' step (0.25 T_R); the beds at the ladder's 0.4 T_R (make_scenes.py says why).

Each rung is split so that the queue (first in, first out) gives the most needed members first:
  ladder_k<k>_h0.1.json     both packings at h = 0.1 m (the k = 1 one's first member, the loose
                            bed of seed 1, is the paper's scene struck as in its Fig. 3)
  ladder_k<k>_h0.01_1.json  both packings at h = 0.01 and 1 m, on the same beds
A rung's beds are prepared once and shared by its members (the daemon's bed cache).

The loose beds' settling frictions are estimates from k = 3's and the k = 1 bed's φ (below) until
a rung's own beds show them within φ ± 0.003 (the bulk φ of each member's bed is in its summary);
a miss gets the rung a new value in SETTLING_FRICTIONS, and the study files written again are new
studies (new request ids).

  deploy/ladder/make_studies.py            writes deploy/studies/ladder_k*.json
  deploy/ladder/make_studies.py --check    fails if a written study differs from what it would write
"""
import json
import pathlib

from generated_files import write_or_check

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENES = ROOT / "deploy" / "scenes"
STUDIES = ROOT / "deploy" / "studies"
# (loose, dense) bed.settling_friction per rung. Loose: k = 3's 0.6 gave φ 0.5545 ± 0.0009 there
# and 0.5572 on the k = 1 bed (seed 1, docs/performance.md): finer grains pack denser by about
# 0.00135 per unit of k (taken as linear in k between the two), and at k = 3 each +0.05 of
# friction packs 0.002 looser (paper_packings.md), so each rung gets the friction that should
# bring it back to 0.554 (estimates, to be checked on the rung's first beds). Dense: k = 3's
# 0.03, not measured at finer grains yet.
SETTLING_FRICTIONS = {2: (0.645, 0.03), 1.5: (0.66, 0.03), 1: (0.68, 0.03)}
SEEDS = {2: [1, 2, 3], 1.5: [1, 2, 3], 1: [1, 2]}
ON_AXIS, OFF_AXIS = {"x": 0.0, "z": 0.0}, {"x": 0.006, "z": 0.0}
IMPACT_POINTS = {2: [ON_AXIS, OFF_AXIS], 1.5: [ON_AXIS, OFF_AXIS], 1: [ON_AXIS]}
FIRST_HEIGHTS = [0.1]
LATER_HEIGHTS = [0.01, 1.0]


def label(k):
    return f"{k:g}"


def study(k, heights, part):
    base = json.loads((SCENES / f"paper_k{label(k)}_phi554.json").read_text())
    grains = sum(c["count"] for c in base["size_distribution"])
    return {"name": f"ladder k = {label(k)} ({grains} grains), h = {part} m: packing x drop height",
            "base": base,
            "axes": [{"path": "projectile.drop_height", "values": heights},
                     {"path": "bed.settling_friction", "values": list(SETTLING_FRICTIONS[k])}],
            "replicas": {"seeds": SEEDS[k], "impact_points": IMPACT_POINTS[k]}}


# The slow way (issue 29): the k = 3 recipe's own bed numerics (deploy/scenes/paper_k3_phi554.json:
# the studies' 0.25 T_R, calm at 10⁻⁴, relaxed 0.01 s), which make_scenes.py's three speed-ups
# replace on the ladder's rungs.
SLOW_BED = {"rayleigh_fraction": 0.25, "settle_energy_ratio": 1e-4, "relax_time": 0.01}


def slow_twin(k):
    """The first member of ladder_k<k>_h0.1 (the loose bed of seed 1, struck on the axis at
    0.1 m), its bed made the slow way: the pair shows whether the ladder's faster bed is the same
    bed (φ within ± 0.003) and gives the same impact at the paper's scale, as k = 3's four seeds
    did (docs/performance.md, "The ladder's recipe, struck"). Run first by `deploy/ladder/run_ladder.sh 1`."""
    base = json.loads((SCENES / f"paper_k{label(k)}_phi554.json").read_text())
    base["bed"].update(SLOW_BED)
    base["name"] = (f"paper_k{label(k)} at phi = 0.554, the ladder rung's scene with its bed made the slow "
                    "way: 0.25 T_R, calm at 1e-4, relaxed 0.01 s")
    return {"name": f"ladder k = {label(k)}, its first member's bed made the slow way (0.25 T_R, "
                    "calm at 1e-4, relaxed 0.01 s)",
            "base": base,
            "axes": [{"path": "projectile.drop_height", "values": FIRST_HEIGHTS},
                     {"path": "bed.settling_friction", "values": [SETTLING_FRICTIONS[k][0]]}],
            "replicas": {"seeds": SEEDS[k][:1], "impact_points": [ON_AXIS]}}


def studies():
    out = {}
    for k in SETTLING_FRICTIONS:
        out[f"ladder_k{label(k)}_h0.1"] = study(k, FIRST_HEIGHTS, "0.1")
        out[f"ladder_k{label(k)}_h0.01_1"] = study(k, LATER_HEIGHTS, "0.01 and 1")
    out["ladder_k1_slow_bed_twin"] = slow_twin(1)
    return out


def main():
    files = {STUDIES / f"{stem}.json": json.dumps(definition, indent=1) + "\n"
             for stem, definition in studies().items()}
    write_or_check(files, "ladder studies", "deploy/ladder/make_studies.py")


if __name__ == "__main__":
    main()
