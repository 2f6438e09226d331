"""Synthetic validation studies whose answers are known (tests/py_validation_report.py): the
collected layout run_studies.py writes (<stem>_runs.csv, results/<job_id>.h5) for the five
studies, 3 beds × 2 impact points per point, with the engine's newer summary fields; and the
edits that make them part-finished or older."""
import itertools
import math

import h5py
import numpy as np
import pandas as pd

import top_view  # deploy/validation, on the path of the test that imports this

G, D_P, RHO_P = 9.81, 0.015, 7865.0
M_P = RHO_P * math.pi / 6 * D_P ** 3
D1, KAPPA = 0.0189, 37.6287
HEIGHTS = [0.01, 0.05, 0.1, 0.5, 1.0]
PACKINGS = {0.52: 0.56, 0.2: 0.58, 0.02: 0.60}  # settling friction → φ
N_COLLAPSE = 4.5
SEEDS = (1, 2, 3)
REPLICAS = [(seed, x) for seed in SEEDS for x in (0.0, 0.006)]  # 3 beds × 2 impact points
JOB_IDS = itertools.count()  # unique over all synthetic studies, as the daemon's job ids
MAX_TIME = 0.2  # the stop rule's max_time: a censored t_c reads this
NEW_FIELDS = ["crater_diameter_bounded_m", "crater_diameter_far_field_m", "crater_diameter_zero_far_field_m",
              "surface_settlement_m", "stopping_time_censored", "peak_acceleration_50us_g", "peak_acceleration_100us_g",
              "peak_acceleration_200us_g", "packing_fraction_surface"]


def katsuragi_motion(speed, dt=1e-5):
    """Integrates m a = m V²/d₁ + κ y − m g downward from (y, V) = (0, speed) until V = 0."""
    t, y, v, rows = 0.0, 0.0, speed, []
    while v > 0:
        a_up = v * v / D1 + KAPPA / M_P * y - G
        rows.append((t, y, -v, a_up))
        v -= a_up * dt
        y += v * dt
        t += dt
    rows += [(t + k * dt, y, 0.0, 0.0) for k in range(1, 50)]  # at rest
    return np.array(rows)


def write_result(path, speed, spin_y=0.0):
    motion = katsuragi_motion(speed)
    t, depth, v, a = motion.T
    t_c = float(t[np.argmax(v >= 0)])
    with h5py.File(path, "w") as f:
        p = f.create_group("observables/projectile")
        for name, column in (("position", 0.5 * D_P - depth), ("velocity", v), ("acceleration", a)):
            values = np.zeros((len(t), 3))
            values[:, 1] = column
            p[f"{name}/value"] = values
            p[f"{name}/time"] = t
        s = f.create_group("observables/summary")
        s["stopping_time"], s["revolution_angle"] = t_c, [0.0, spin_y * t_c, 0.0]
        # θ on a 12 x 12 grid of 5 mm cells: dying twice as fast below the projectile.
        times = np.linspace(0, t_c, 12)
        g = f.create_group("observables/granular_temperature_slice")
        theta = np.zeros((len(times), 12, 12))
        y_cells = -0.06 + (np.arange(12) + 0.5) * 0.005
        for k, tk in enumerate(times):
            centre = 0.5 * D_P - np.interp(tk, t, depth)
            theta[k] = np.where(y_cells[:, None] < centre, np.exp(-6 * tk / t_c), np.exp(-3 * tk / t_c))
        g["value"], g["time"], g["grain_count"] = theta, times, np.full_like(theta, 10)
        g.attrs["origin"], g.attrs["cell_size"] = [-0.03, -0.06, 0.0], 0.005
        # The bed's first and last frames (the top views): a flat layer of grains, dented.
        grid = np.linspace(-0.05, 0.05, 21)
        gx, gz = [a.ravel() for a in np.meshgrid(grid, grid)]
        first = np.stack([gx, np.full_like(gx, -0.0025), gz], axis=1)
        last = first.copy()
        last[:, 1] -= 0.01 * np.exp(-(gx**2 + gz**2) / 0.02**2)
        f["particles/bed/position/value"], f["particles/bed/radius"] = [first, last], np.full(len(gx), 0.0025)
        top_view.write(f, f)  # what run_studies.py archives for spun members struck on the axis
        hm = f.create_group("observables/height_map")
        hm["initial"], hm["final"] = np.zeros((8, 8)), -np.eye(8) * 0.001


def summary_row(h, phi, rng, o):
    """One member's summary.json fields; `o` the point's options (see synthetic_studies)."""
    delta = 0.0
    for _ in range(50):  # δ = c (D_p² H)^{1/3} φ^{-n}, H = h + δ: fixed point
        delta = 0.05 * (D_P ** 2 * (h + delta)) ** (1 / 3) * phi ** -N_COLLAPSE * 0.56 ** N_COLLAPSE * o.get("scale", 1.0)
    delta *= o.get("delta_factor", 1.0) * (1 + 0.03 * rng.standard_normal())
    big_h = h + delta
    d_c = 0.06 * big_h ** o.get("diameter_exponent", 0.25) * o.get("d_factor", 1.0) * (1 + 0.03 * rng.standard_normal())
    v2 = 2 * G * h
    # a_y,peak ∝ (V_p²)^p (p = 1 is the paper's), higher on denser beds; the 50/200 µs windows
    # read 10 % higher and lower than the 100 µs one.
    peak = 30 * v2 ** o.get("peak_exponent", 1.0) * (phi / 0.56) ** 3 * (1 + 0.03 * rng.standard_normal())
    censored = o.get("censored", False)
    t_c = MAX_TIME if censored else 0.035 * o.get("t_factor", 1.0) * (1 + 0.05 * rng.standard_normal())
    no_crater = o.get("no_crater", False)  # against the initial surface: the whole surface sank
    far = d_c * o.get("far_factor", 1.0)
    return {"penetration_depth_m": delta, "crater_diameter_m": 0.0 if no_crater else d_c,
            "crater_diameter_bounded_m": 0.0 if no_crater else d_c, "crater_diameter_far_field_m": far,
            "crater_diameter_zero_far_field_m": 0.8 * far, "surface_settlement_m": -0.0025 if no_crater else -0.0002,
            "crater_diameter_zero_m": 0.05 * big_h ** 0.25, "stopping_time_s": t_c, "stopping_time_censored": censored,
            "simulated_time_s": MAX_TIME if censored else t_c + 0.02,
            "stopping_time_90_s": 0.025 * o.get("t_factor", 1.0), "peak_acceleration_g": peak,
            "peak_acceleration_100us_g": peak, "peak_acceleration_50us_g": 1.1 * peak, "peak_acceleration_200us_g": 0.9 * peak,
            "rebound_m": o.get("rebound", 0.0005 * (1 + 5 * h)) * (1 + 0.1 * rng.standard_normal()),
            "packing_fraction": phi + 0.001 * rng.standard_normal(), "packing_fraction_surface": phi - 0.01,
            "impact_speed_m_s": math.sqrt(v2), "projectile_diameter_m": o.get("d_p", D_P),
            "projectile_mass_kg": o.get("rho_p", RHO_P) * math.pi / 6 * o.get("d_p", D_P) ** 3}


def members(points, rng, collected, results=True):
    """Rows of a study's runs CSV: each point (dict of axes, φ, h, options) with every replica,
    and their result files (none if not `results`: a study whose files are absent)."""
    rows = []
    for i, (axes, phi, h, options) in enumerate(points):
        for r, (seed, x) in enumerate(REPLICAS):
            job = f"{next(JOB_IDS):016x}"
            o = dict(options)
            o.update(options.get("per_seed", {}).get(seed, {}))
            row = {"member": len(rows), "point": i, "replica": r, "job_id": job, "state": "SUCCEEDED", **axes,
                   "seed": seed, "impact_x_m": x, "impact_z_m": 0.0, **summary_row(h, phi, rng, o)}
            rows.append(row)
            if results:
                write_result(collected / "results" / f"{job}.h5", math.sqrt(2 * G * h), o.get("spin", 0.0))
    return pd.DataFrame(rows)


OFF = "mu = 0 (all off, rolling too)"


def synthetic_studies(collected, **o):
    """The five studies with the paper's answers; `o` changes them: diameter_exponent (D_c ∝
    H^b), peak_exponent (a_y,peak ∝ (V_p²)^p), spin_rebound (Δy_rebound with spin, m),
    frictionless_censored (t_c without friction cut off at MAX_TIME)."""
    rng = np.random.default_rng(1)
    (collected / "results").mkdir(parents=True)
    base = {k: o[k] for k in ("diameter_exponent", "peak_exponent") if k in o}
    # One bed's t_c at (φ = 0.56, h = 0.5 m) is censored (max_time ended the run): no data.
    censor = {"per_seed": {1: {"censored": True}}}
    height = [({"bed.settling_friction": mu, "projectile.drop_height": h}, phi, h,
               {**base, **(censor if (mu, h) == (0.52, 0.5) else {})}) for mu, phi in PACKINGS.items() for h in HEIGHTS]
    table = members(height, rng, collected)
    table.to_csv(collected / "validation_height_packing_runs.csv", index=False)
    # Some result files are absent (the report must cope): bed 3's at h = 0.05 m, loosest beds.
    lost = table[(table["seed"] == 3) & (table["projectile.drop_height"] == 0.05) & (table["bed.settling_friction"] == 0.52)]
    for job in lost["job_id"]:
        (collected / "results" / f"{job}.h5").unlink()
    # Without friction: δ 4×, no crater against the initial surface but 1.5× against the far
    # field, t_c censored (t_90 4×), no rebound.
    cases = ["mu != 0 (all on)", OFF, "mu_gp != 0 only", "mu_gp, mu_gw != 0 (mu_gg = 0)"]
    frictionless = {"scale": 4.0, "no_crater": True, "far_factor": 1.5, "t_factor": 4.0, "rebound": 2e-6,
                    "censored": o.get("frictionless_censored", False)}
    friction = [({"projectile.drop_height": h, "friction": c, "bed.settling_friction": 0.52}, 0.56, h,
                 {**base, **(frictionless if k else {})}) for h in (0.02, 0.1, 0.5) for k, c in enumerate(cases)]
    members(friction, rng, collected).to_csv(collected / "validation_friction_runs.csv", index=False)
    # Spin about y: δ × (1 + 0.2 K), D_c × (1 + 0.1 K), t_c × (1 + 0.05 K), rebound gone.
    spin = [({"spin": f"K_w/K_v = {r:g} about {a}", "projectile.drop_height": 0.1, "bed.settling_friction": 0.52}, 0.56, 0.1,
             {**base, "spin": 100 * r, "delta_factor": (1 + 0.2 * r) if a == "y" else 1.0, "d_factor": 1 + 0.1 * r,
              "t_factor": 1 + 0.05 * r, "rebound": o.get("spin_rebound", 5e-6)})
            for r, a in ((0.1, "y"), (0.5, "y"), (1, "y"), (2, "y"), (1, "x"), (2, "x"), (1, "z"))]
    members(spin, rng, collected).to_csv(collected / "validation_spin_runs.csv", index=False)
    scale = [({"projectile.drop_height": 0.1, "bed.settling_friction": 0.52}, 0.56, 0.1, {**base, "scale": 1.05})]
    members(scale, rng, collected).to_csv(collected / "validation_scale_runs.csv", index=False)
    # The projectile series on the loosest beds at h = 0.1 m, without result files: named cases
    # as make_studies.py writes them, so ρ_p and D_p come from each run's summary (m_p, D_p).
    projectile = [({"projectile": f"rho_p = {rho:g} kg/m3, D_p = {1e3 * d:g} mm", "bed.settling_friction": 0.52}, 0.56,
                   0.1, {**base, "d_p": d, "rho_p": rho, "delta_factor": (rho / RHO_P) ** 0.5 * (d / D_P) ** (2 / 3),
                         "d_factor": (rho / RHO_P) ** 0.25 * (d / D_P) ** 0.75})
                  for rho, d in ((2685, 0.015), (7865, 0.015), (11865, 0.015), (7865, 0.005), (7865, 0.03))]
    members(projectile, rng, collected, results=False).to_csv(collected / "validation_projectile_runs.csv", index=False)


def edit_runs(collected, stem, edit):
    """Replaces a study's runs CSV by edit(its table)."""
    path = collected / f"{stem}_runs.csv"
    edit(pd.read_csv(path)).to_csv(path, index=False)


def keep_only(collected, stem, keep):
    """Drops the rows of a study's runs CSV for which keep(row table) is false: members not yet run."""
    edit_runs(collected, stem, lambda table: table[keep(table)])


def old_results(table):
    """The table as results written before the engine's newer summary fields: none of them."""
    return table.drop(columns=[c for c in NEW_FIELDS + ["simulated_time_s"] if c in table])


def under_way(collected):
    """The studies as they stand part way through the reproduction, from older results (none of
    the newer summary fields): the densest beds struck from one height only, two friction cases
    at two heights (no crater without friction), one spin case, no scale or projectile member."""
    keep_only(collected, "validation_height_packing",
              lambda t: (t["bed.settling_friction"] != 0.02) | (t["projectile.drop_height"] == 0.01))
    keep_only(collected, "validation_friction",
              lambda t: t["projectile.drop_height"].isin([0.1, 0.5]) & t["friction"].str.startswith("mu "))
    keep_only(collected, "validation_spin", lambda t: t["spin"] == "K_w/K_v = 0.1 about y")
    for stem in ("validation_height_packing", "validation_friction", "validation_spin"):
        edit_runs(collected, stem, old_results)
    (collected / "validation_scale_runs.csv").unlink()
    (collected / "validation_projectile_runs.csv").unlink()
