#!/usr/bin/python3
"""Writes the study files of the paper's reproduction (issue 17) into deploy/studies/ from the
scaled scenes deploy/scenes/paper_k3.json and paper_k4.json, so the four studies share one base
and one replica design. Run it after editing a scene or the design below; the study files are
committed (each is a complete StudyDefinition that `crater study submit FILE` takes as it is).

Design (docs/validation.md, "How the studies were made"):
- every point has 4 replicas: beds of seeds 1 and 2, each struck on the axis and 6 mm off it,
  so error bars include the bed-to-bed spread, not only the impact point's;
- φ is set as in the paper, by the grain-grain friction while settling (lower → denser):
  bed.settling_friction 0.52 (the loosest, the paper's φ = 0.554 figures), 0.2 and 0.02;
- friction cases and spin run on the loosest beds at h = 0.1 m, as the paper's figures 10-13;
- the time step is 0.25 T_R, not the scene's 0.09: paired on the same beds (paper_3x, h = 0.1 m,
  6 pairs; h = 1 m, the fastest impact) it changed no observable beyond its standard error
  while running 2.7-3x faster (docs/validation/time_step.md).
"""
import copy
import json
import math
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[2]
REPLICAS = {"seeds": [1, 2], "impact_points": [{"x": 0.0, "z": 0.0}, {"x": 0.006, "z": 0.0}]}
HEIGHTS = [0.01, 0.05, 0.1, 0.5, 1.0]  # m: V_p 0.44 to 4.43 m/s, Fr^-1 0.75 to 0.0075
SETTLING_FRICTIONS = [0.52, 0.2, 0.02]
# bed.settling_friction giving the paper's end packings on paper_k3 at RAYLEIGH_FRACTION, seeds 1
# and 2 within ± 0.003 (docs/validation/paper_packings.md; scenes paper_k3_phi554/632.json).
# Not used by the committed study files, which were made with SETTLING_FRICTIONS.
PAPER_PACKING_FRICTIONS = {0.554: 0.60, 0.632: 0.03}
LOOSE = SETTLING_FRICTIONS[0]
RAYLEIGH_FRACTION = 0.25
SPIN_HEIGHT = 0.1
SPIN_RATIOS = [0.1, 0.5, 1.0, 2.0]  # K_w/K_v about y (0 is the height study's h = 0.1 m point)
FRICTIONLESS = {f"coefficients.{pair}.{c}": 0 for pair in ("grain_grain", "grain_projectile", "grain_wall")
                for c in ("friction", "rolling_friction")}


def scene(name):
    base = json.loads((ROOT / "deploy/scenes" / f"{name}.json").read_text())
    base["numerics"]["rayleigh_fraction"] = RAYLEIGH_FRACTION
    return base


def loose(base, height):
    b = copy.deepcopy(base)
    b["bed"]["settling_friction"] = LOOSE
    b["projectile"]["drop_height"] = height
    return b


def spin_rate(ratio, height, diameter, gravity=9.81):
    """|ω| (rad/s) giving K_w/K_v = ratio: K_w/K_v = (2/5) r² ω² / V², V = √(2 g h)."""
    speed = math.sqrt(2 * gravity * height)
    return speed / (diameter / 2) * math.sqrt(5 * ratio / 2)


def height_packing(base):
    return {"name": "validation: drop height x packing fraction (paper's figures 3-9)", "base": base,
            "axes": [{"path": "bed.settling_friction", "values": SETTLING_FRICTIONS},
                     {"path": "projectile.drop_height", "values": HEIGHTS}],
            "replicas": REPLICAS}


def friction(base):
    cases = [{"label": "mu != 0 (all on)", "set": {}},
             {"label": "mu = 0 (all off, rolling too)", "set": FRICTIONLESS},
             {"label": "mu_gp != 0 only", "set": {k: v for k, v in FRICTIONLESS.items() if "projectile" not in k}},
             {"label": "mu_gp, mu_gw != 0 (mu_gg = 0)",
              "set": {"coefficients.grain_grain.friction": 0, "coefficients.grain_grain.rolling_friction": 0}}]
    return {"name": "validation: the four friction cases (paper's figures 10-11)", "base": loose(base, 0.1),
            "axes": [{"path": "projectile.drop_height", "values": [0.02, 0.1, 0.5]},
                     {"name": "friction", "cases": cases}],
            "replicas": REPLICAS}


def spin(base):
    d = base["projectile"]["diameter"]
    cases = [{"label": f"K_w/K_v = {r:g} about y", "set": {"projectile.spin.y": spin_rate(r, SPIN_HEIGHT, d)}}
             for r in SPIN_RATIOS]
    cases += [{"label": f"K_w/K_v = 1 about {axis}", "set": {f"projectile.spin.{axis}": spin_rate(1.0, SPIN_HEIGHT, d)}}
              for axis in ("x", "z")]
    return {"name": "validation: projectile spin (paper's figures 12-14)", "base": loose(base, SPIN_HEIGHT),
            "axes": [{"name": "spin", "cases": cases}], "replicas": REPLICAS}


def scale(base_k4):
    return {"name": "validation: grain scale k = 4 at h = 0.1 m (k = 3 is the height study's point)",
            "base": loose(base_k4, 0.1), "axes": [], "replicas": REPLICAS}


def main():
    k3, k4 = scene("paper_k3"), scene("paper_k4")
    studies = {"validation_height_packing": height_packing(k3), "validation_spin": spin(k3),
               "validation_friction": friction(k3), "validation_scale": scale(k4)}
    for stem, study in studies.items():
        path = ROOT / "deploy/studies" / f"{stem}.json"
        path.write_text(json.dumps(study, indent=1) + "\n")
        print(f"wrote {path.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
