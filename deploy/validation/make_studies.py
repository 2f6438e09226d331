#!/usr/bin/python3
"""Writes the study files of the paper's reproduction into deploy/studies/ from the scaled scenes
deploy/scenes/paper_k3.json and paper_k4.json, so the studies share one base and one replica
design. Run it after editing a scene or the design below; the study files are committed (each is a
complete StudyDefinition that `crater study submit FILE` takes as it is).

Design (docs/validation.md, "How the studies were made"; issue 26's second version):
- every point has 6 replicas: beds of seeds 1, 2 and 3, each struck on the axis and 6 mm off it.
  The beds are the independent samples (two impact points on one bed are not), so a point's
  uncertainty is a standard error over 3 beds with its t-factor;
- φ is set as in the paper, by the grain-grain friction while settling (higher → looser), tuned
  on paper_k3 to the paper's loosest and densest packings, φ = 0.554 and 0.632 (SETTLING_FRICTIONS);
- drop heights 2.5 mm to 2 m (V_p 0.22 to 6.3 m/s) on both packings, where the paper says δ(V_p)
  turns non-linear at the top;
- friction cases on the loosest beds at four heights, all friction on against all off, so that the
  frictionless D_c ∝ H^b can be fitted; spin about y (K_ω/K_v 0.1-2) and about x and z (1, 2) at
  h = 0.1 m; the projectile's density (2685-11865 kg/m³) and diameter (10-30 mm) at h = 0.1 m.
  D_p = 5 mm is left out at this grain scale: D_p/d = 1.7 (it enters the ladder at finer grains);
- the time step is 0.25 T_R, not the scene's 0.09: paired on the same beds (paper_3x, h = 0.1 m,
  6 pairs; h = 1 m, the fastest impact) it changed no observable beyond its standard error
  while running 2.7-3x faster (docs/validation/time_step.md).
Submit the studies in the order of the verdicts that need them (reproduce.sh does):
height_packing, friction, spin, projectile, scale.
"""
import copy
import json
import math
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[2]
# bed.settling_friction giving the paper's loosest and densest packings on paper_k3 at 0.25 T_R
# (bulk φ of the prepared beds, session 10's bisection: 0.6 → 0.5542 on seed 1, 0.65 → 0.5519 and
# 0.5526, 0.7 → 0.5501; 0.03 → 0.6317 and 0.6311 on seeds 1 and 2, 0.04 → 0.6302 and 0.6284;
# 0.6 → 0.5540 on seed 2; docs/validation/paper_packings.md; scenes paper_k3_phi554/632.json).
LOOSE_SETTLING_FRICTION = 0.6    # φ = 0.554
DENSE_SETTLING_FRICTION = 0.03   # φ = 0.632
REPLICAS = {"seeds": [1, 2, 3], "impact_points": [{"x": 0.0, "z": 0.0}, {"x": 0.006, "z": 0.0}]}
HEIGHTS = [0.0025, 0.005, 0.01, 0.05, 0.1, 0.5, 1.0, 2.0]  # m: V_p 0.22 to 6.26 m/s
SETTLING_FRICTIONS = [LOOSE_SETTLING_FRICTION, DENSE_SETTLING_FRICTION]
LOOSE = SETTLING_FRICTIONS[0]
RAYLEIGH_FRACTION = 0.25
SPIN_HEIGHT = 0.1
SPIN_RATIOS = [0.1, 0.5, 1.0, 2.0]  # K_w/K_v about y (0 is the height study's h = 0.1 m point)
SPIN_RATIOS_XZ = [1.0, 2.0]  # about x and z
FRICTION_HEIGHTS = [0.02, 0.1, 0.5, 1.0]
PROJECTILE_DENSITIES = [2685.0, 4500.0, 7865.0, 11865.0]  # kg/m³, at D_p = 15 mm
PROJECTILE_DIAMETERS = [0.010, 0.015, 0.020, 0.030]       # m, at 7865 kg/m³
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
             {"label": "mu = 0 (all off, rolling too)", "set": FRICTIONLESS}]
    return {"name": "validation: friction on and off at four heights (paper's figures 10-11)",
            "base": loose(base, 0.1),
            "axes": [{"path": "projectile.drop_height", "values": FRICTION_HEIGHTS},
                     {"name": "friction", "cases": cases}],
            "replicas": REPLICAS}


def spin(base):
    d = base["projectile"]["diameter"]
    cases = [{"label": f"K_w/K_v = {r:g} about y", "set": {"projectile.spin.y": spin_rate(r, SPIN_HEIGHT, d)}}
             for r in SPIN_RATIOS]
    cases += [{"label": f"K_w/K_v = {r:g} about {axis}", "set": {f"projectile.spin.{axis}": spin_rate(r, SPIN_HEIGHT, d)}}
              for axis in ("x", "z") for r in SPIN_RATIOS_XZ]
    return {"name": "validation: projectile spin (paper's figures 12-14)", "base": loose(base, SPIN_HEIGHT),
            "axes": [{"name": "spin", "cases": cases}], "replicas": REPLICAS}


def projectile(base):
    """The paper's other projectiles (its Supplemental Material): density at D_p = 15 mm, then
    diameter at steel's density, on the loosest beds at h = 0.1 m."""
    steel, d_p = base["materials"]["projectile"]["density"], base["projectile"]["diameter"]
    cases = [{"label": f"rho_p = {rho:g} kg/m3, D_p = {1e3 * d_p:g} mm", "set": {"materials.projectile.density": rho}}
             for rho in PROJECTILE_DENSITIES]
    cases += [{"label": f"rho_p = {steel:g} kg/m3, D_p = {1e3 * d:g} mm", "set": {"projectile.diameter": d}}
              for d in PROJECTILE_DIAMETERS if d != d_p]
    return {"name": "validation: projectile density and diameter (paper's Supplemental Material)",
            "base": loose(base, 0.1), "axes": [{"name": "projectile", "cases": cases}], "replicas": REPLICAS}


def scale(base_k4):
    return {"name": "validation: grain scale k = 4 at h = 0.1 m (k = 3 is the height study's point)",
            "base": loose(base_k4, 0.1), "axes": [], "replicas": REPLICAS}


def main():
    k3, k4 = scene("paper_k3"), scene("paper_k4")
    studies = {"validation_height_packing": height_packing(k3), "validation_friction": friction(k3),
               "validation_spin": spin(k3), "validation_projectile": projectile(k3),
               "validation_scale": scale(k4)}
    for stem, study in studies.items():
        path = ROOT / "deploy/studies" / f"{stem}.json"
        path.write_text(json.dumps(study, indent=1) + "\n")
        print(f"wrote {path.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
