#!/usr/bin/python3
"""The report's grain-size ladder (deploy/validation/report_scale.py) on synthetic rungs whose
answer is known: δ and the other observables linear in d̄/D_p with bed-to-bed noise, the k = 1
runs at the law's own value. The rung of a run must be read from its grain count (trimmed beds
included), the packing from the rung's frictions, and the straight line through the coarser
rungs must land on the law at the paper's d̄/D_p within its stated interval, and off it when the
law is not a line. Also the ladder's study files: written by deploy/ladder/make_studies.py.

usage: py_validation_scale.py --source-dir REPO --binary-dir BUILD
"""
import argparse
import math
import pathlib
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
sys.path[:0] = [str(ROOT / "client" / "python"), str(ROOT / "deploy" / "validation")]
import report_scale as S  # noqa: E402 (under test)
from report_text import Report  # noqa: E402

D_P = 0.015
PAPER_X = 1e-3 / D_P
TRIMMED = 0.984  # a trimmed bed keeps ≈ 98.4 % of its grains


def law(x, height, packing):
    """δ (m) of the synthetic ladder: linear in x = d̄/D_p, growing with h, denser shallower."""
    base = 0.01 * (height / 0.1) ** 0.3 * (1.0 if packing == "loose" else 0.6)
    return base * (1.0 + 2.0 * x)


def ladder(rng, rungs=(4, 3, 2, 1.5, 1), seeds=(1, 2, 3), noise=0.02, shape=law):
    rows = []
    for k in rungs:
        frictions = {"loose": 0.6 + 0.05 * (k == 2), "dense": 0.03}  # a rung may have its own friction
        for packing, friction in frictions.items():
            for h in S.LADDER_HEIGHTS:
                for seed in seeds:
                    delta = shape(k * PAPER_X, h, packing) * (1.0 + noise * rng.standard_normal())
                    rows.append({"grains": round(TRIMMED * S.PAPER_GRAINS / k**3), "bed.settling_friction": friction,
                                 "projectile.drop_height": h, "seed": seed, "impact_x_m": 0.0, "impact_z_m": 0.0,
                                 "penetration_depth_m": delta, "crater_diameter_bounded_m": 4.0 * delta,
                                 "stopping_time_90_s": 2.0 * delta, "peak_acceleration_g": 1e3 * delta,
                                 "packing_fraction": 0.554 if packing == "loose" else 0.632,
                                 "projectile_diameter_m": D_P})
    return pd.DataFrame(rows)


class Rungs(unittest.TestCase):
    def test_the_rung_from_the_grain_count(self):
        for k in (4, 3, 2, 1.5, 1):
            self.assertEqual(S.grain_scale(round(S.PAPER_GRAINS / k**3)), k)
            self.assertEqual(S.grain_scale(round(TRIMMED * S.PAPER_GRAINS / k**3)), k, "a trimmed bed")
        self.assertEqual(S.grain_scale(34315), 3)  # paper_k3_phi554's trimmed bed, seed 1

    def test_a_section_needs_two_rungs_with_their_grain_counts(self):
        runs = ladder(np.random.default_rng(5))
        self.assertTrue(S.has_rungs(runs))
        self.assertFalse(S.has_rungs(runs[runs["grains"] == runs["grains"].max()]), "one rung")
        self.assertFalse(S.has_rungs(runs.drop(columns=["grains"])), "results without a grain count")
        self.assertFalse(S.has_rungs(pd.DataFrame()))

    def test_the_packing_from_the_rung_frictions(self):
        runs = S.with_rungs(ladder(np.random.default_rng(1)), D_P)
        self.assertEqual(set(runs["packing"]), {"loose", "dense"})
        loose = runs[runs["packing"] == "loose"]
        self.assertTrue((loose["packing_fraction"] == 0.554).all(), "k = 2's own loose friction")
        self.assertAlmostEqual(float(runs[runs["k"] == 1]["d_over_Dp"].iloc[0]), PAPER_X)


class Extrapolation(unittest.TestCase):
    def test_a_line_is_found_exactly(self):
        x = np.array([0.1, 0.2, 0.3])
        value, se = S.linear_extrapolation(x, 2.0 + 3.0 * x, [0.01, 0.01, 0.01], 0.05)
        self.assertAlmostEqual(value, 2.15, places=12)
        # The intercept's se of an equal-weight line: σ √(1/n + (x0 − x̄)² / Σ(x − x̄)²).
        self.assertAlmostEqual(se, 0.01 * math.sqrt(1 / 3 + 0.15**2 / 0.02), places=12)

    def test_without_errors_the_scatter_gives_the_error(self):
        x = np.array([0.1, 0.2, 0.3, 0.4])
        value, se = S.linear_extrapolation(x, 0.554 + 0.0 * x, [0.0] * 4, 0.05)
        self.assertAlmostEqual(value, 0.554, places=12)
        self.assertLess(se, 1e-12)
        value, se = S.linear_extrapolation(x, x + np.array([0.01, -0.01, -0.01, 0.01]), [math.nan] * 4, 0.0)
        self.assertAlmostEqual(value, 0.0, places=12)  # the bumps are orthogonal to the line
        self.assertGreater(se, 0.0)

    def test_one_rung_gives_no_line(self):
        self.assertTrue(math.isnan(S.linear_extrapolation([0.1, 0.1], [1.0, 1.1], [0.1, 0.1], 0.0)[0]))

    def test_the_coarse_rungs_predict_the_paper_scale(self):
        table = S.extrapolations(S.rung_points(S.with_rungs(ladder(np.random.default_rng(2)), D_P)), PAPER_X)
        deltas = table[table["observable"] == "penetration_depth_m"]
        self.assertEqual(len(deltas), 6)  # 2 packings x 3 heights
        for _, r in deltas.iterrows():
            truth = law(PAPER_X, r["projectile.drop_height"], r["packing"])
            self.assertEqual(r["rungs"], 4, "k = 4, 3, 2 and 1.5; not k = 1")
            self.assertLess(abs(r["extrapolated"] - truth), 4.0 * r["extrapolated_se"] + 1e-12, r.to_dict())
            self.assertLess(abs(r["k1_mean"] - truth), 0.05 * truth)

    def test_a_curved_law_misses(self):
        """δ ∝ (1 + 30 x²): the straight line through k = 4 … 1.5 overshoots the paper's scale."""
        def curved(x, height, packing):
            return law(0.0, height, packing) * (1.0 + 30.0 * x**2)
        runs = S.with_rungs(ladder(np.random.default_rng(3), noise=0.002, shape=curved), D_P)
        table = S.extrapolations(S.rung_points(runs), PAPER_X)
        r = table[table["observable"] == "penetration_depth_m"].iloc[0]
        self.assertGreater(abs(r["extrapolated"] - r["k1_mean"]), 4.0 * r["extrapolated_se"], r.to_dict())


class Section(unittest.TestCase):
    def test_writes_the_figure_the_tables_and_the_rows(self):
        with tempfile.TemporaryDirectory() as tmp:
            report = Report(pathlib.Path(tmp))
            S.scale_section(report, ladder(np.random.default_rng(4)), D_P)
            text = "\n\n".join(report.parts)
            for name in ("ladder.png", "ladder_points.csv", "ladder_extrapolation.csv"):
                self.assertTrue((report.figures / name).exists(), name)
            self.assertIn("k = 4: 18 runs, k = 3: 18 runs, k = 2: 18 runs, k = 1.5: 18 runs, k = 1: 18 runs", text)
            self.assertEqual(text.count("| loose | "), 15)  # 3 heights x 5 observables


class StudyFiles(unittest.TestCase):
    def test_the_ladder_studies_are_what_make_studies_writes(self):
        subprocess.run([sys.executable, str(ROOT / "deploy/ladder/make_studies.py"), "--check"], check=True)
        subprocess.run([sys.executable, str(ROOT / "deploy/ladder/make_scenes.py"), "--check"], check=True)


if __name__ == "__main__":
    unittest.main()
