#!/usr/bin/python3
"""The reproduction's report (deploy/validation/report.py) on synthetic studies whose answers
are known: D_c ∝ H^b, δ φ^n ∝ (D_p² H)^{1/3}, a Katsuragi drag with the paper's d₁ and κ, θ
dying below the projectile first. The report must find them (verdict "reproduced"), and must
not when the synthetic crater grows as H^0.4 instead of H^{1/4}.

usage: py_validation_report.py --source-dir REPO --binary-dir BUILD
"""
import argparse
import itertools
import math
import os
import pathlib
import re
import subprocess
import sys
import tempfile
import unittest

import h5py
import numpy as np
import pandas as pd

_parser = argparse.ArgumentParser()
_parser.add_argument("--source-dir", default=".")
_parser.add_argument("--binary-dir", default="build")
_ARGS, _rest = _parser.parse_known_args()
sys.argv[1:] = _rest
ROOT = pathlib.Path(_ARGS.source_dir).resolve()
LIBRARY = pathlib.Path(_ARGS.binary_dir).resolve() / "solver" / "libcrater_scaling.so"
G, D_P, RHO_P = 9.81, 0.015, 7865.0
M_P = RHO_P * math.pi / 6 * D_P ** 3
D1, KAPPA = 0.0189, 37.6287
HEIGHTS = [0.01, 0.05, 0.1, 0.5, 1.0]
PACKINGS = {0.52: 0.56, 0.2: 0.58, 0.02: 0.60}  # settling friction → φ
N_COLLAPSE = 4.5
REPLICAS = [(1, 0.0), (1, 0.006), (2, 0.0), (2, 0.006)]
JOB_IDS = itertools.count()  # unique over all synthetic studies, as the daemon's job ids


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
        hm = f.create_group("observables/height_map")
        hm["initial"], hm["final"] = np.zeros((8, 8)), -np.eye(8) * 0.001


def summary_row(h, phi, rng, diameter_exponent, scale=1.0):
    delta = 0.0
    for _ in range(50):  # δ = c (D_p² H)^{1/3} φ^{-n}, H = h + δ: fixed point
        delta = 0.05 * (D_P ** 2 * (h + delta)) ** (1 / 3) * phi ** -N_COLLAPSE * 0.56 ** N_COLLAPSE * scale
    delta *= 1 + 0.03 * rng.standard_normal()
    big_h = h + delta
    return {"penetration_depth_m": delta, "crater_diameter_m": 0.06 * big_h ** diameter_exponent * (1 + 0.03 * rng.standard_normal()),
            "crater_diameter_zero_m": 0.05 * big_h ** 0.25, "stopping_time_s": 0.035 * (1 + 0.05 * rng.standard_normal()),
            "stopping_time_90_s": 0.025, "peak_acceleration_g": (10 + 30 * 2 * G * h) * (phi / 0.56) ** 3 * (1 + 0.03 * rng.standard_normal()),
            "rebound_m": 0.0005 * (1 + 0.1 * rng.standard_normal()), "packing_fraction": phi + 0.001 * rng.standard_normal(),
            "impact_speed_m_s": math.sqrt(2 * G * h), "projectile_diameter_m": D_P, "projectile_mass_kg": M_P}


def members(points, rng, collected, diameter_exponent):
    """Rows of a study's runs CSV: each point (dict of axes, φ, scale) with every replica, and
    their result files."""
    rows = []
    for i, (axes, phi, h, scale) in enumerate(points):
        for r, (seed, x) in enumerate(REPLICAS):
            job = f"{next(JOB_IDS):016x}"
            row = {"member": len(rows), "point": i, "replica": r, "job_id": job, "state": "SUCCEEDED", **axes,
                   "seed": seed, "impact_x_m": x, "impact_z_m": 0.0,
                   **summary_row(h, phi, rng, diameter_exponent, scale)}
            rows.append(row)
            write_result(collected / "results" / f"{job}.h5", math.sqrt(2 * G * h), axes.get("_spin", 0.0))
    return pd.DataFrame(rows).drop(columns=["_spin"], errors="ignore")


def synthetic_studies(collected, diameter_exponent=0.25):
    rng = np.random.default_rng(1)
    (collected / "results").mkdir(parents=True)
    height = [({"bed.settling_friction": mu, "projectile.drop_height": h}, phi, h, 1.0)
              for mu, phi in PACKINGS.items() for h in HEIGHTS]
    members(height, rng, collected, diameter_exponent).to_csv(collected / "validation_height_packing_runs.csv", index=False)
    cases = ["mu != 0 (all on)", "mu = 0 (all off, rolling too)", "mu_gp != 0 only", "mu_gp, mu_gw != 0 (mu_gg = 0)"]
    friction = [({"projectile.drop_height": h, "friction": c, "bed.settling_friction": 0.52}, 0.56, h, 4.0 if k else 1.0)
                for h in (0.02, 0.1, 0.5) for k, c in enumerate(cases)]
    members(friction, rng, collected, diameter_exponent).to_csv(collected / "validation_friction_runs.csv", index=False)
    spin = [({"spin": f"K_w/K_v = {r:g} about {a}", "projectile.drop_height": 0.1, "bed.settling_friction": 0.52,
              "_spin": 100 * r}, 0.56, 0.1, 1 + 0.2 * r) for r, a in ((0.1, "y"), (0.5, "y"), (1, "y"), (2, "y"), (1, "x"), (1, "z"))]
    members(spin, rng, collected, diameter_exponent).to_csv(collected / "validation_spin_runs.csv", index=False)
    scale = [({"projectile.drop_height": 0.1, "bed.settling_friction": 0.52}, 0.56, 0.1, 1.05)]
    members(scale, rng, collected, diameter_exponent).to_csv(collected / "validation_scale_runs.csv", index=False)


def edit_runs(collected, stem, edit):
    """Replaces a study's runs CSV by edit(its table)."""
    path = collected / f"{stem}_runs.csv"
    edit(pd.read_csv(path)).to_csv(path, index=False)


def keep_only(collected, stem, keep):
    """Drops the rows of a study's runs CSV for which keep(row table) is false: members not yet run."""
    edit_runs(collected, stem, lambda table: table[keep(table)])


def without_craters(table, case):
    """The table with D_c = 0 (no crater rim found) for every run of friction case `case`."""
    table.loc[table["friction"] == case, "crater_diameter_m"] = 0.0
    return table


def under_way(collected):
    """The studies as they stand part way through the reproduction: the densest beds struck from
    one height only, two friction cases at two heights (no crater without friction), one spin
    case, no scale member."""
    keep_only(collected, "validation_height_packing",
              lambda t: (t["bed.settling_friction"] != 0.02) | (t["projectile.drop_height"] == 0.01))
    keep_only(collected, "validation_friction",
              lambda t: t["projectile.drop_height"].isin([0.1, 0.5]) & t["friction"].str.startswith("mu "))
    # Without friction the engine finds no crater rim (D_c = 0): nothing to fit, no ratio to form.
    edit_runs(collected, "validation_friction", lambda t: without_craters(t, "mu = 0 (all off, rolling too)"))
    keep_only(collected, "validation_spin", lambda t: t["spin"] == "K_w/K_v = 0.1 about y")
    (collected / "validation_scale_runs.csv").unlink()


def run_report(tmp, diameter_exponent, partial=False, edit=None):
    """Writes the report of the synthetic studies (part way through if `partial`; `edit`, if
    given, changes the collected studies first) and returns its docs directory."""
    collected, docs = tmp / "collected", tmp / "docs"
    synthetic_studies(collected, diameter_exponent)
    if partial:
        under_way(collected)
    if edit:
        edit(collected)
    readings = tmp / "readings.md"  # the hand-written part: result 1 read, result 7 left empty
    readings.write_text("Readings of the synthetic study.\n\n## 1\n\nThe synthetic crater grows as H^(1/4).\n\n## 7\n\n")
    subprocess.run([sys.executable, str(ROOT / "deploy/validation/report.py"), "--collected", str(collected),
                    "--docs", str(docs), "--readings", str(readings)], check=True,
                   env={**os.environ, "PYTHONPATH": str(ROOT / "client/python"), "CRATER_SCALING_LIB": str(LIBRARY)})
    return docs


def verdicts(markdown):
    return {int(m.group(1)): (m.group(2), m.group(3).strip()) for m in
            re.finditer(r"^\| (\d) \| [^|]* \| [^|]* \| ([^|]*) \| ([^|]*) \|$", markdown, re.M)}


class ValidationReport(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.docs = run_report(pathlib.Path(cls.tmp.name) / "quarter", 0.25)
        cls.rows = verdicts((cls.docs / "validation.md").read_text())

    def test_finds_the_crater_exponent(self):
        crater, verdict = self.rows[1]
        b, sigma = map(float, re.match(r"b = ([\d.]+) ± ([\d.]+)", crater).groups())
        self.assertLess(abs(b - 0.25), 3 * sigma)
        self.assertEqual(verdict, "reproduced")

    def test_finds_the_collapse_exponent(self):
        crater, verdict = self.rows[2]
        n, sigma = map(float, re.match(r"n = ([\d.]+) ± ([\d.]+)", crater).groups())
        self.assertLess(abs(n - N_COLLAPSE), 3 * sigma)
        self.assertEqual(verdict, "reproduced")

    def test_reads_the_stopping_time_per_packing(self):
        # The synthetic t_c is 35 ms ± 5 % on every bed, within 30 % of t_o = 36.5 ms.
        crater, verdict = self.rows[5]
        self.assertEqual(verdict, "reproduced")
        means = [float(m) for m in re.findall(r"t_c = ([\d.]+) ±", crater)]
        self.assertEqual(len(means), 3, crater)
        for mean in means:  # 16 runs of 5 % noise each: the mean's sd is 0.4 ms
            self.assertAlmostEqual(mean, 35.0, delta=1.5)

    def test_a_packing_far_from_t_o_at_one_height_makes_result_5_partly(self):
        def densest_bounces_at_half_a_metre(table):  # t_c = 5 ms there, 35 ms elsewhere
            rows = (table["bed.settling_friction"] == 0.02) & (table["projectile.drop_height"] == 0.5)
            table.loc[rows, "stopping_time_s"] = 0.005
            return table
        docs = run_report(pathlib.Path(self.tmp.name) / "bounce", 0.25,
                          edit=lambda c: edit_runs(c, "validation_height_packing", densest_bounces_at_half_a_metre))
        crater, verdict = verdicts((docs / "validation.md").read_text())[5]
        self.assertEqual(verdict, "partly", crater)
        self.assertIn("by height 5–", crater)

    def test_finds_katsuragi_drag_and_the_defluidised_region(self):
        d1 = float(re.match(r"d₁ = ([\d.]+)", self.rows[4][0]).group(1))
        self.assertAlmostEqual(d1, D1, delta=0.05 * D1)
        self.assertEqual(self.rows[6][1], "reproduced")

    def test_writes_every_figure_and_table(self):
        for name in ("crater_diameter_vs_H", "depth_vs_H_and_Vp", "depth_collapse", "deceleration", "inertial_drag",
                     "stopping_time", "velocity_rebound", "temperature_slices", "friction_cases", "spin", "spin_by_axis",
                     "crater_top_views"):
            self.assertTrue((self.docs / "validation" / f"{name}.png").exists(), name)
        for name in ("height_packing_points", "spin_about_y", "scale"):
            self.assertTrue((self.docs / "validation" / f"{name}.csv").exists(), name)

    def test_quotes_the_hand_written_readings(self):
        text = (self.docs / "validation.md").read_text()
        self.assertIn("## Reading the verdicts", text)
        self.assertRegex(text, r"\*\*1\. [^*]+\*\* The synthetic crater grows as H\^\(1/4\)\.")
        self.assertNotIn("**7.", text, "an empty reading is left out")
        self.assertNotIn("Readings of the synthetic study", text, "text before the first result is not a reading")

    def test_refuses_a_wrong_crater_exponent(self):
        docs = run_report(pathlib.Path(self.tmp.name) / "steep", 0.4)
        self.assertEqual(verdicts((docs / "validation.md").read_text())[1][1], "not")


class ReportUnderWay(unittest.TestCase):
    """--no-wait writes the report from whatever has finished: a packing with too few heights
    stays out of the fits and is named, the studies with nothing to compare say pending."""

    def test_writes_what_has_finished(self):
        with tempfile.TemporaryDirectory() as tmp:
            text = (run_report(pathlib.Path(tmp), 0.25, partial=True) / "validation.md").read_text()
        rows = verdicts(text)
        self.assertIn("Not yet in the figures (fewer than 3 drop heights finished): the beds settled at μ = 0.02", text)
        crater, verdict = rows[1]
        self.assertEqual(verdict, "reproduced", crater)
        self.assertEqual(crater.count("φ = "), 2, "only the two packings with every height are fitted")
        self.assertEqual(rows[8][1], "pending")
        self.assertIn("D_c: no crater found", rows[7][0])
        self.assertIn("t_90 ×", rows[7][0])


if __name__ == "__main__":
    unittest.main()
