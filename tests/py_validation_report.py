#!/usr/bin/python3
"""The reproduction's report (deploy/validation/report.py) on synthetic studies whose answers
are known: D_c ∝ H^b, δ φ^n ∝ (D_p² H)^{1/3}, a Katsuragi drag with the paper's d₁ and κ, θ
dying below the projectile first (tests/validation_synthetic.py writes them). The report must
find them (every result "reproduced" by the rule of deploy/validation/verdicts.py), and must not
when one clause of a result is broken (H^0.4, a_y,peak ∝ (V_p²)^0.75, the rebound kept with
spin, a censored t_c): then "partly". The rule itself, the t-factor over beds and the older
fields' fall-back are tested on numbers whose answers are known.

usage: py_validation_report.py --source-dir REPO --binary-dir BUILD
"""
import argparse
import math
import os
import pathlib
import re
import subprocess
import sys
import tempfile
import unittest

import numpy as np
import pandas as pd

_parser = argparse.ArgumentParser()
_parser.add_argument("--source-dir", default=".")
_parser.add_argument("--binary-dir", default="build")
_ARGS, _rest = _parser.parse_known_args()
sys.argv[1:] = _rest
ROOT = pathlib.Path(_ARGS.source_dir).resolve()
LIBRARY = pathlib.Path(_ARGS.binary_dir).resolve() / "solver" / "libcrater_scaling.so"
os.environ.setdefault("CRATER_SCALING_LIB", str(LIBRARY))
sys.path[:0] = [str(ROOT / "client" / "python"), str(ROOT / "deploy" / "validation")]
import validation_data as D  # noqa: E402 (the definitions under test)
import verdicts as V  # noqa: E402 (the rule under test)
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from validation_synthetic import D1, N_COLLAPSE, edit_runs, synthetic_studies, under_way  # noqa: E402


def run_report(tmp, partial=False, edit=None, **options):
    """Writes the report of the synthetic studies (part way through if `partial`; `edit`, if
    given, changes the collected studies first; `options` go to synthetic_studies) and returns
    its docs directory."""
    collected, docs = tmp / "collected", tmp / "docs"
    synthetic_studies(collected, **options)
    if partial:
        under_way(collected)
    if edit:
        edit(collected)
    readings = tmp / "readings.md"  # the hand-written part: result 1 read, result 7 left empty
    readings.write_text("Readings of the synthetic study.\n\n## 1\n\nThe synthetic crater grows as H^(1/4).\n\n## 7\n\n"
                        "## 8\n\nOne thing is not reproduced: the rebound.\n")
    subprocess.run([sys.executable, str(ROOT / "deploy/validation/report.py"), "--collected", str(collected),
                    "--docs", str(docs), "--readings", str(readings)], check=True,
                   env={**os.environ, "PYTHONPATH": str(ROOT / "client/python"), "CRATER_SCALING_LIB": str(LIBRARY)})
    return docs


def verdicts(markdown):
    """{result: (crater's numbers, clause summary, verdict)} from the summary table."""
    return {int(m.group(1)): (m.group(2).strip(), m.group(3).strip(), m.group(4).strip()) for m in
            re.finditer(r"^\| (\d) \| [^|]* \| [^|]* \| ([^|]*) \| ([^|]*) \| ([^|]*) \|$", markdown, re.M)}


def clause(markdown, text):
    """The state of the clause whose paper text starts with `text` (first match)."""
    m = re.search(r"^- " + re.escape(text) + r".*→ \*\*(\w+)\*\*", markdown, re.M)
    return m.group(1) if m else None


class Rule(unittest.TestCase):
    """The verdict rule itself (verdicts.py), on numbers whose answer is known."""

    def test_t_factor_for_the_beds(self):
        self.assertAlmostEqual(V.t_factor(3), 4.303, places=3)
        self.assertAlmostEqual(V.t_factor(2), 12.706, places=3)
        self.assertAlmostEqual(V.t_factor(5), 2.776, places=3)
        self.assertTrue(math.isnan(V.t_factor(1)))

    def test_replicas_of_a_bed_are_averaged_before_the_error(self):
        # bed 1 struck twice (1.0, 3.0 → 2.0), beds 2 and 3 once (4.0, 6.0): three samples.
        runs = pd.DataFrame({"seed": [1, 1, 2, 3], "impact_x_m": [0, 0.006, 0, 0], "impact_z_m": 0.0,
                             "y": [1.0, 3.0, 4.0, 6.0]})
        e = V.over_beds(runs, "y")
        self.assertEqual(e.n, 3)
        self.assertAlmostEqual(e.value, 4.0)
        self.assertAlmostEqual(e.se, 2.0 / math.sqrt(3))
        self.assertAlmostEqual(e.half, 4.303 * 2.0 / math.sqrt(3), places=3)
        self.assertIn("3 beds × 2 impact points", e.what)

    def test_value_clause(self):
        self.assertEqual(V.in_band("", "", V.Estimate(0.27, 0.01, 3), 0.2, 0.3, "").state, V.HOLDS)
        # 0.33 is 0.03 out of the band, within t·se = 4.30 × 0.01: holds on 3 beds ...
        self.assertEqual(V.in_band("", "", V.Estimate(0.33, 0.01, 3), 0.2, 0.3, "").state, V.HOLDS)
        # ... but not 5.7 se out, and not on 2 beds on its error bar alone.
        self.assertEqual(V.in_band("", "", V.Estimate(0.357, 0.01, 3), 0.2, 0.3, "").state, V.FAILS)
        self.assertEqual(V.in_band("", "", V.Estimate(0.33, 0.01, 2), 0.2, 0.3, "").state, V.PENDING)
        self.assertEqual(V.in_band("", "", V.Estimate(0.33, math.nan, 1), 0.2, 0.3, "").state, V.FAILS)
        # An interval wider than the band (0.1 wide) cannot make a value outside it hold.
        self.assertEqual(V.in_band("", "", V.Estimate(0.5, 0.1, 3), 0.2, 0.3, "").state, V.PENDING)

    def test_direction_clause(self):
        self.assertEqual(V.positive("", "", V.Estimate(1.0, 0.1, 3), "").state, V.HOLDS)
        self.assertEqual(V.positive("", "", V.Estimate(0.3, 0.1, 3), "").state, V.PENDING)  # 0.3 − 0.43 < 0
        self.assertEqual(V.positive("", "", V.Estimate(-0.1, 0.1, 3), "").state, V.FAILS)

    def test_verdict_from_clauses(self):
        c = {s: V.Clause("", "", "", s) for s in (V.HOLDS, V.FAILS, V.PENDING)}
        self.assertEqual(V.verdict([c["holds"]] * 3), "reproduced")
        self.assertEqual(V.verdict([c["holds"], c["holds"], c["fails"]]), "partly")
        self.assertEqual(V.verdict([c["fails"], c["fails"]]), "not")
        self.assertEqual(V.verdict([c["holds"], c["pending"]]), "pending")
        self.assertEqual(V.verdict([c["holds"], c["pending"], c["fails"]]), "partly")
        self.assertEqual(V.verdict([]), "pending")


class Definitions(unittest.TestCase):
    """Which definition a table uses (validation_data.py): the newer field when every run has it,
    else the older one, named; censoring from the flag, else from the simulated time."""

    def test_falls_back_to_the_older_field_and_says_so(self):
        new = pd.DataFrame({"crater_diameter_bounded_m": [0.03, 0.04], "crater_diameter_m": [0.05, 0.04]})
        self.assertEqual(D.definition(new, "crater_diameter")[0], "crater_diameter_bounded_m")
        mixed = new.assign(crater_diameter_bounded_m=[0.03, math.nan])  # one older result: no mixing
        column, words = D.definition(mixed, "crater_diameter")
        self.assertEqual(column, "crater_diameter_m")
        self.assertIn("older field", words)
        self.assertEqual(D.peak_column(pd.DataFrame({"peak_acceleration_g": [1.0]}), 100), "peak_acceleration_g")
        self.assertIsNone(D.peak_column(pd.DataFrame({"peak_acceleration_g": [1.0]}), 50))

    def test_censoring_from_the_flag_or_the_simulated_time(self):
        flagged = pd.DataFrame({"stopping_time_s": [0.03, 0.2], "stopping_time_censored": [False, True]})
        self.assertEqual(list(D.censored(flagged)[0]), [False, True])
        older = pd.DataFrame({"stopping_time_s": [0.03, 0.2], "simulated_time_s": [0.05, 0.2]})
        flag, words = D.censored(older)
        self.assertEqual(list(flag), [False, True])
        self.assertIn("how older results are told", words)
        self.assertTrue(math.isnan(D.uncensored_times(older)["stopping_time_s"].iloc[1]))
        # An older result read through the current RunSummary: the flag's default False, but
        # t_c at the simulated time still marks it.
        served = older.assign(stopping_time_censored=[False, False])
        self.assertEqual(list(D.censored(served)[0]), [False, True])

    def test_runs_near_the_container_bottom(self):
        # Bed 70 mm deep, D_p 15 mm: a projectile stopped 10 mm above the bottom is within a D_p
        # of it, one stopped 20 mm above is not.
        runs = pd.DataFrame({"bed_height_m": [0.07, 0.07], "penetration_depth_m": [0.06, 0.05],
                             "projectile_diameter_m": [0.015, 0.015]})
        self.assertEqual(list(D.near_bottom(runs)), [True, False])
        members = pd.DataFrame({"state": ["FAILED", "FAILED", "SUCCEEDED"],
                                "reason": [D.BOTTOM_REACHED + ": the bed (0.069 m) is too shallow", "killed", math.nan]})
        self.assertEqual(list(D.bottom_reached(members).index), [0])
        self.assertEqual(len(D.bottom_reached(members.drop(columns="reason"))), 0)  # older tables

    def test_top_view_is_the_highest_cap(self):
        import top_view
        # Two grains of radius 1 mm, the second 1.5 mm along x and 1 mm higher. Each cell holds
        # the highest cap over its centre: the second's where it covers the cell, else the first's
        # (exactly, from the cell centre's distance), NaN outside both discs.
        position = np.array([[0.0, 0.0, 0.0], [0.0015, 0.001, 0.0]])
        cell = 0.0001
        height, origin = top_view.surface_raster(position, np.array([0.001, 0.001]), cell=cell)

        def expected(i, j):
            x, z = origin[0] + (i + 0.5) * cell, origin[1] + (j + 0.5) * cell
            caps = [y + math.sqrt(0.001**2 - (x - cx) ** 2 - (z - cz) ** 2)
                    for cx, y, cz in position if (x - cx) ** 2 + (z - cz) ** 2 < 0.001**2]
            return max(caps) if caps else math.nan

        for j in range(height.shape[0]):
            for i in range(height.shape[1]):
                if math.isnan(expected(i, j)):
                    self.assertTrue(math.isnan(height[j, i]), (i, j))
                else:
                    self.assertAlmostEqual(height[j, i], expected(i, j), delta=1e-12)
        self.assertAlmostEqual(np.nanmax(height), 0.002, delta=5e-6)  # the top, within (cell/√2)²/2r

    def test_a_physical_failure_is_not_retried(self):
        import run_studies
        self.assertTrue(run_studies.is_physical(D.BOTTOM_REACHED + ": the bed (0.069 m) is too shallow"))
        self.assertFalse(run_studies.is_physical("the solver was killed (signal 9)"))

    def test_a_newer_field_all_zero_is_not_in_the_results(self):
        served = pd.DataFrame({"packing_fraction_surface": [0.0, 0.0], "packing_fraction": [0.56, 0.56]})
        self.assertEqual(D.definition(served, "packing_fraction_surface")[0], "packing_fraction")


class ValidationReport(unittest.TestCase):
    """The synthetic studies with the paper's answers: every result reproduced."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.docs = run_report(pathlib.Path(cls.tmp.name) / "paper")
        cls.text = (cls.docs / "validation.md").read_text()
        cls.rows = verdicts(cls.text)

    def test_every_result_reproduced(self):
        for number in range(1, 9):
            crater, clauses, verdict = self.rows[number]
            self.assertEqual(verdict, "reproduced", f"result {number}: {crater} ({clauses})")
            self.assertRegex(clauses, r"^(\d) of \1 hold$")

    def test_finds_the_crater_exponent(self):
        b, half = map(float, re.match(r"b = ([\d.]+) ± ([\d.]+)", self.rows[1][0]).groups())
        self.assertLess(abs(b - 0.25), max(half, 0.01))

    def test_finds_the_collapse_exponent(self):
        n, half = map(float, re.match(r"n = ([\d.]+) ± ([\d.]+)", self.rows[2][0]).groups())
        self.assertLess(abs(n - N_COLLAPSE), max(half, 0.1))

    def test_result_3_fits_the_exponent_and_the_windows(self):
        exponents = [float(m) for m in re.findall(r"∝ \(V_p²\)\^([\d.]+)", self.rows[3][0])]
        self.assertEqual(len(exponents), 3)
        for e in exponents:
            self.assertAlmostEqual(e, 1.0, delta=0.03)
        for window in ("50 µs", "100 µs", "200 µs"):
            self.assertIn(f"{window} window", self.text)

    def test_the_t_factor_and_the_sampling_are_stated(self):
        self.assertIn("(95 %, 3 beds × 2 impact points)", self.text)
        self.assertIn("t = 12.71, 4.30", self.text)
        self.assertIn("## The verdict rule", self.text.replace("**The verdict rule**", "## The verdict rule"))

    def test_censored_stopping_time_is_not_data(self):
        # Bed 1's t_c at (φ = 0.56, h = 0.5 m) is censored at 0.2 s: taken as data it would put
        # that point's mean at 90 ms; left out, the point keeps the other beds' 35 ms.
        points = pd.read_csv(self.docs / "validation" / "height_packing_points.csv")
        at = points[(points["bed.settling_friction"] == 0.52) & (points["projectile.drop_height"] == 0.5)].iloc[0]
        self.assertAlmostEqual(at["stopping_time_s_mean"], 0.035, delta=0.004)
        self.assertIn("Censored t_c (flagged by stopping_time_censored", self.text)

    def test_frictionless_crater_against_the_far_field(self):
        self.assertIn("D_c of the profile minus the far-field settlement", self.text)
        r = float(re.search(r"D_c ×([\d.]+)", self.rows[7][0]).group(1))
        self.assertAlmostEqual(r, 1.5, delta=0.1)

    def test_new_field_definitions_are_named(self):
        self.assertIn("D_c here: D_c, rim searched from r_0 to min(2 r_0, 0.8 R)", self.text)
        self.assertIn("surface φ (within 2 D_p below it) = 0.550", self.text)

    def test_finds_katsuragi_drag_and_the_defluidised_region(self):
        d1 = float(re.match(r"d₁ = ([\d.]+)", self.rows[4][0]).group(1))
        self.assertAlmostEqual(d1, D1, delta=0.05 * D1)

    def test_writes_every_figure_and_table(self):
        for name in ("crater_diameter_vs_H", "depth_vs_H_and_Vp", "depth_crater_vs_Vp", "depth_collapse", "deceleration",
                     "inertial_drag", "stopping_time", "velocity_rebound", "temperature_slices", "temperature_below_above",
                     "friction_cases", "spin", "spin_depth_fit", "spin_by_axis", "crater_top_views", "projectile_series"):
            self.assertTrue((self.docs / "validation" / f"{name}.png").exists(), name)
        for name in ("height_packing_points", "spin_about_y", "scale", "projectile_points"):
            self.assertTrue((self.docs / "validation" / f"{name}.csv").exists(), name)

    def test_a_reading_that_disagrees_with_the_rule_is_marked(self):
        # Result 8 is reproduced here, clause by clause; its reading says something is not.
        self.assertRegex(self.text, r"\*\*8\. [^*]+\*\* One thing is not reproduced: the rebound\. \*\(This reading")

    def test_quotes_the_hand_written_readings(self):
        self.assertIn("## Reading the verdicts", self.text)
        self.assertRegex(self.text, r"\*\*1\. [^*]+\*\* The synthetic crater grows as H\^\(1/4\)\.")
        self.assertNotIn("**7.", self.text, "an empty reading is left out")
        self.assertNotIn("Readings of the synthetic study", self.text, "text before the first result is not a reading")


class BrokenClauses(unittest.TestCase):
    """One clause broken per result: D_c ∝ H^0.4, a_y,peak ∝ (V_p²)^0.75 (the issue's case), the
    rebound not suppressed by spin, the densest beds bouncing at h = 0.5 m. Each result with
    other clauses holding is "partly", never "reproduced"."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()

        def densest_bounces_at_half_a_metre(table):  # t_c = 5 ms there, 35 ms elsewhere
            rows = (table["bed.settling_friction"] == 0.02) & (table["projectile.drop_height"] == 0.5)
            table.loc[rows, "stopping_time_s"] = 0.005
            return table
        cls.docs = run_report(pathlib.Path(cls.tmp.name) / "broken", diameter_exponent=0.4, peak_exponent=0.75,
                              spin_rebound=5e-4, frictionless_censored=True,
                              edit=lambda c: edit_runs(c, "validation_height_packing", densest_bounces_at_half_a_metre))
        cls.text = (cls.docs / "validation.md").read_text()
        cls.rows = verdicts(cls.text)

    def test_a_wrong_crater_exponent_fails_its_clause(self):
        self.assertEqual(clause(self.text, "D_c ∝ H^b, b = 1/4"), "fails")
        self.assertEqual(self.rows[1][2], "partly", self.rows[1])

    def test_a_sublinear_peak_is_not_reproduced(self):
        self.assertEqual(clause(self.text, "a_y,peak ∝ V_p² (φ = 0.560"), "fails")
        self.assertEqual(clause(self.text, "a_y,peak higher for denser beds"), "holds")
        self.assertEqual(self.rows[3][2], "partly")

    def test_spin_that_keeps_the_rebound_is_partly(self):
        self.assertEqual(clause(self.text, "rebound suppressed at every K ≥ 0.1"), "fails")
        self.assertEqual(clause(self.text, "δ +40 % at K = 2"), "holds")
        self.assertEqual(self.rows[8][2], "partly")
        self.assertIn("5 of 6 hold, 1 fails", self.rows[8][1])

    def test_a_censored_stopping_time_is_a_bound_not_a_value(self):
        # t_c without friction cut off at 0.2 s: a ratio ≥ 5.7 to the frictional 35 ms, above
        # the ~4× band (within 35 %) whatever the true t_c: the clause fails on its bound.
        self.assertIn("t_c ~4× (h = 0.1 m) [within 35 % of 4]: ×≥5.", self.text)
        self.assertEqual(clause(self.text, "t_c ~4× (h = 0.1 m)"), "fails")
        self.assertEqual(self.rows[7][2], "partly")

    def test_a_packing_far_from_t_o_at_one_height_makes_result_5_partly(self):
        crater, _, verdict = self.rows[5]
        self.assertEqual(verdict, "partly", crater)
        self.assertIn("by height 5–", crater)


class ReportUnderWay(unittest.TestCase):
    """--no-wait writes the report from whatever has finished, here from older results: a
    packing with too few heights stays out of the fits and is named, the studies with nothing to
    compare say pending, the older fields are used and named."""

    def test_writes_what_has_finished(self):
        with tempfile.TemporaryDirectory() as tmp:
            text = (run_report(pathlib.Path(tmp), partial=True) / "validation.md").read_text()
        rows = verdicts(text)
        self.assertIn("Not yet in the figures (fewer than 3 drop heights finished): the beds settled at μ = 0.02", text)
        crater, _, verdict = rows[1]
        self.assertEqual(verdict, "reproduced", crater)
        self.assertEqual(crater.count("φ = "), 2, "only the two packings with every height are fitted")
        self.assertEqual(rows[8][2], "pending")
        self.assertIn("D_c: no crater found", rows[7][0])
        self.assertIn("t_90 ×", rows[7][0])
        self.assertIn("rim searched out to the wall (older field)", text)
        self.assertIn("the surface φ is not in these results", text)
        self.assertIn("only one window in these results", text)


if __name__ == "__main__":
    unittest.main()
