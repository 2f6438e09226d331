#!/usr/bin/python3
"""The bed twins' verdict (deploy/ladder/bed_twin.py) on synthetic members whose answer is known:
a reference rung of three loose beds with a chosen bed-to-bed sd (and members that must not count:
off the axis, another height, the dense packing), twin pairs just inside and just outside that
spread and the φ tolerance, and the fast twin found among the rung's other members.

usage: py_bed_twin.py --source-dir REPO --binary-dir BUILD
"""
import pathlib
import subprocess
import sys
import tempfile

import numpy as np
import pandas as pd

from crater_test_support import CraterTestCase, run_tests

ROOT = pathlib.Path(__file__).resolve().parents[1]  # the checkout this test is part of
sys.path.insert(0, str(ROOT / "deploy" / "ladder"))
import bed_twin as B  # noqa: E402 (under test)

DEPTHS = [0.0100, 0.0110, 0.0120]  # sd 0.001 over a mean of 0.011: 9.09 %
RELATIVE_SD = 0.001 / 0.011
BASE = {"packing_fraction": 0.554, "crater_diameter_bounded_m": 0.04, "stopping_time_90_s": 0.02,
        "peak_acceleration_g": 20.0, "preparation_wall_seconds": 3000.0, "wall_seconds": 2000.0,
        "steps": 26000}


def member(seed, depth, friction=0.6, height=0.1, x=0.0, state="SUCCEEDED", **changes):
    row = {"state": state, "seed": seed, "bed.settling_friction": friction, "projectile.drop_height": height,
           "impact_x_m": x, "impact_z_m": 0.0, "penetration_depth_m": depth, **BASE}
    # The other observables vary from bed to bed as δ does, so every spread is RELATIVE_SD.
    for column in ("crater_diameter_bounded_m", "stopping_time_90_s", "peak_acceleration_g"):
        row[column] = BASE[column] * depth / 0.011
    row["packing_fraction"] = 0.554 + (depth - 0.011)
    row.update(changes)
    return row


def reference_rung():
    rows = [member(seed, d) for seed, d in enumerate(DEPTHS, start=1)]
    rows += [member(1, 0.05, x=0.006), member(2, 0.05, height=1.0), member(3, 0.05, friction=0.03),
             member(4, 0.05, state="FAILED")]
    return pd.DataFrame(rows)


class ReferenceSpread(CraterTestCase):
    def test_only_the_loose_on_axis_members_at_the_twins_height_count(self):
        n, spread = B.relative_spread(reference_rung())
        self.assertEqual(n, 3)
        self.assertAlmostEqual(spread["penetration_depth_m"], RELATIVE_SD, places=12)
        self.assertAlmostEqual(spread["peak_acceleration_g"], RELATIVE_SD, places=12)

    def test_the_finest_rung_with_three_beds_judges(self):
        spreads = [("k = 3", 3, {"x": 0.1}), ("k = 2", 3, {"x": 0.05}), ("k = 1.5", 2, {"x": 0.01})]
        self.assertEqual(B.judged_spread(spreads)[0], "k = 2")
        self.assertIsNone(B.judged_spread([("k = 1.5", 2, {"x": 0.01})]))


class Verdicts(CraterTestCase):
    reference = ("k = 2", 3, {c: RELATIVE_SD for c in B.OBSERVABLES})

    def test_a_shift_inside_the_spread_passes_and_one_outside_fails(self):
        slow = 0.0150
        inside, outside = slow * (1 + 0.99 * RELATIVE_SD), slow * (1 - 1.01 * RELATIVE_SD)
        self.assertEqual(B.verdict("penetration_depth_m", inside, slow, self.reference), "yes")
        self.assertEqual(B.verdict("penetration_depth_m", outside, slow, self.reference), "no")

    def test_phi_is_held_to_its_absolute_tolerance(self):
        self.assertEqual(B.verdict("packing_fraction", 0.5569, 0.5541, self.reference), "yes")
        self.assertEqual(B.verdict("packing_fraction", 0.5510, 0.5541, self.reference), "no")

    def test_without_a_rung_of_three_beds_there_is_no_verdict(self):
        self.assertEqual(B.verdict("penetration_depth_m", 0.015, 0.015, None), "no spread yet")


class Script(CraterTestCase):
    def run_script(self, twins, validation):
        return subprocess.run([sys.executable, str(ROOT / "deploy/ladder/bed_twin.py"), "--twins", str(twins),
                               "--validation", str(validation)], check=True, capture_output=True,
                              text=True).stdout

    def test_the_table_from_archived_members(self):
        with tempfile.TemporaryDirectory() as tmp:
            tmp = pathlib.Path(tmp)
            (tmp / "ladder/data").mkdir(parents=True)
            reference_rung().to_csv(tmp / "ladder/data/ladder_k2_h0.1_runs.csv", index=False)
            self.assertIn("not finished yet: the slow twin", self.run_script(tmp, tmp))
            slow = member(1, 0.0160, friction=0.68)
            pd.DataFrame([slow]).to_csv(tmp / "ladder_k1_slow_bed_twin_runs.csv", index=False)
            self.assertIn("not finished yet: the fast twin", self.run_script(tmp, tmp))
            fast = member(1, 0.0160 * (1 + 2 * RELATIVE_SD), friction=0.68,
                          packing_fraction=slow["packing_fraction"] + 0.001, preparation_wall_seconds=1500.0)
            # The rung's other members (another bed, the dense packing, another height) are not the pair.
            others = [member(2, 0.03, friction=0.68), member(1, 0.03, friction=0.03),
                      member(1, 0.03, friction=0.68, height=1.0), member(1, 0.03, friction=0.68, state="FAILED")]
            pd.DataFrame(others + [fast]).to_csv(tmp / "ladder/data/ladder_k1_h0.1_runs.csv", index=False)
            rows = {line.split("|")[1].strip(): line for line in self.run_script(tmp, tmp).splitlines()
                    if line.startswith("| ")}
            self.assertTrue(rows["φ"].rstrip(" |").endswith("yes"), rows["φ"])
            self.assertTrue(rows["δ"].rstrip(" |").endswith("no"), rows["δ"])
            self.assertIn(f"{2 * RELATIVE_SD:+.1%}", rows["δ"])
            self.assertIn("0.50×", rows["bed wall s"])
            self.assertTrue(np.isclose(RELATIVE_SD, 0.0909, atol=1e-4))


if __name__ == "__main__":
    run_tests()
