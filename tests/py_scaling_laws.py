"""crater_client.scaling, the ctypes binding of the solver's scaling laws (crater_scaling): the
same hand-worked values as test_scaling_laws.cpp (PHYSICS.md's table at μ_rep = 0.52, the
paper's Katsuragi constants at μ_rep = 0.6, t_o), numpy broadcasting, the auto-sizing's
expected_crater against the laws composed one by one, and the error when the library is absent."""
import math
import os
import pathlib
import sys

import numpy as np

from crater_test_support import CraterTestCase, run_tests

RHO_P, RHO, D_P, G = 7865.0, 2600.0, 0.015, 9.81
# PHYSICS.md, "Worked values": h, V_p, Fr⁻¹, D_c Uehara, δ Uehara, δ Katsuragi (m, m/s).
TABLE = [(0.01, 0.44, 0.75, 26.8e-3, 7.9e-3, 11.0e-3),
         (0.1, 1.40, 0.075, 41.4e-3, 14.0e-3, 19.1e-3),
         (1.0, 4.43, 0.0075, 71.1e-3, 28.8e-3, 33.0e-3)]
TABLE_TOLERANCE = 0.06e-3  # printed to 0.1 mm, plus the rounding of H


def near(got, want, relative=5e-6):
    return abs(got - want) <= relative * abs(want)


class ScalingLawsTest(CraterTestCase):
    @classmethod
    def setUpClass(cls):
        sys.path.insert(0, str(pathlib.Path(cls.source_dir) / "client" / "python"))
        from crater_client import scaling
        cls.library = pathlib.Path(cls.binary_dir) / "solver" / scaling.LIBRARY_NAME
        os.environ[scaling.ENV_VAR] = str(cls.library)
        scaling.load_library()
        cls.scaling = scaling

    def test_missing_library(self):
        scaling = self.scaling
        bogus = pathlib.Path("/nonexistent") / scaling.LIBRARY_NAME
        try:
            scaling.load_library(bogus)
        except FileNotFoundError as e:
            self.expect(str(bogus) in str(e) and scaling.ENV_VAR in str(e),
                        f"a missing library names where it looked and {scaling.ENV_VAR}")
            return
        raise AssertionError("load_library of a missing file did not raise")

    def test_table(self):
        s = self.scaling
        m_p = s.sphere_mass(RHO_P, D_P)
        self.expect(near(m_p, 0.0138986), f"m_p = {m_p:.6g} kg")
        d1, kappa = s.katsuragi_constants(RHO_P, RHO, 0.52, D_P)
        for h, v_p, inv_fr, dc, du, dk in TABLE:
            speed = s.free_fall_speed(h)
            self.expect(abs(speed - v_p) < 0.005, f"h = {h}: V_p = {speed:.4f} m/s (table {v_p})")
            self.expect(near(s.inverse_froude(D_P, speed), inv_fr, 1e-12), f"h = {h}: Fr⁻¹ = {inv_fr}")
            depth = s.katsuragi_depth(m_p, d1, kappa, speed)
            total = h + depth
            for name, got, want in [("δ Katsuragi", depth, dk),
                                    ("D_c Uehara", s.uehara_diameter(RHO_P, RHO, 0.52, D_P, total), dc),
                                    ("δ Uehara", s.uehara_depth(RHO_P, RHO, 0.52, D_P, total), du)]:
                self.expect(abs(got - want) <= TABLE_TOLERANCE,
                            f"h = {h}: {name} = {got * 1e3:.2f} mm (table {want * 1e3:.1f})")

    def test_hand_values(self):
        s = self.scaling
        t_o = s.goldman_umbanhowar_time(RHO_P, RHO, D_P)
        self.expect(near(t_o, 0.0364651) and abs(t_o - 0.0365) < 5e-5, f"t_o = {t_o:.6f} s")
        d1, kappa = s.katsuragi_constants(RHO_P, RHO, 0.6, D_P)
        self.expect(near(d1, 0.0189063) and near(kappa, 37.6287),
                    f"μ_rep = 0.6: d₁ = {d1:.6f} m, κ = {kappa:.4f} N/m (paper 0.0189, 37.6287)")
        m_p = s.sphere_mass(RHO_P, D_P)
        self.expect(near(s.katsuragi_xi(m_p, d1), 0.735133), "ξ = m_p/d₁ = 0.735133 kg/m")
        self.expect(near(s.katsuragi_drag(m_p, d1, kappa, 1.4, 0.02), 2.19343), "F(1.4 m/s, 20 mm) = 2.19343 N")
        self.expect(near(s.katsuragi_inertial_acceleration(d1, 1.4), 103.669), "V²/d₁ = 103.669 m/s²")
        self.expect(near(s.inertial_acceleration(30.0, 0.01, kappa, m_p), 12.7363),
                    "a_y + g − (κ/m_p) y = 12.7363 m/s² at a_y = 30, y = 10 mm")
        self.expect(near(s.uehara_diameter(RHO_P, RHO, 0.52, D_P, 0.1), 0.0396726)
                    and near(s.uehara_depth(RHO_P, RHO, 0.52, D_P, 0.1), 0.0132195),
                    "Uehara at H = 0.1 m: D_c = 39.6726 mm, δ = 13.2195 mm")
        constants = s.seguin_constants()
        self.expect(constants == {"A": (0.37, 0.01), "beta": (0.61, 0.02), "lambda": (0.40, 0.04)},
                    f"Seguin's constants {constants}")
        self.expect(near(s.seguin_depth(RHO_P, RHO, D_P, 0.1), 0.0232862)
                    and near(s.seguin_depth(RHO_P, RHO, D_P, 0.1, limit="lower"), 0.0205413),
                    "Seguin at H = 0.1 m: 23.2862 mm, lower limits 20.5413 mm")
        self.expect(near(s.collapse_variable(D_P, 0.1), 0.0282311), "D_p^{2/3} H^{1/3} = 0.0282311 m")
        self.expect(near(s.collapsed_depth(0.02, 0.6, 4.5), 0.00200775), "δ φ^{9/2} = 0.00200775 m")
        self.expect(near(s.lambert_w0(1.0), 0.567143, 1e-6) and math.isnan(s.lambert_w0(-1.0)),
                    "W₀(1) = 0.567143; below −1/e it is NaN, not a crash")

    def test_arrays_and_expected_crater(self):
        s = self.scaling
        h = np.array([0.01, 0.1, 1.0])
        got = s.expected_crater(RHO_P, RHO, 0.52, D_P, h)
        self.expect(isinstance(got["diameter_uehara"], np.ndarray) and got["diameter_uehara"].shape == (3,),
                    "expected_crater broadcasts over an array of drop heights")
        m_p = s.sphere_mass(RHO_P, D_P)
        d1, kappa = s.katsuragi_constants(RHO_P, RHO, 0.52, D_P)
        depth = s.katsuragi_depth(m_p, d1, kappa, s.free_fall_speed(h))
        dc = s.uehara_diameter(RHO_P, RHO, 0.52, D_P, h + depth)
        self.expect(np.array_equal(got["depth_katsuragi"], depth) and np.array_equal(got["diameter_uehara"], dc),
                    "the auto-sizing's expected_crater equals the laws called one by one, bit for bit")
        grid = s.uehara_depth(RHO_P, RHO, np.array([[0.4], [0.6]]), D_P, h)
        self.expect(grid.shape == (2, 3), f"arguments broadcast together: shape {grid.shape}")
        self.expect(isinstance(s.sphere_mass(RHO_P, D_P), float), "scalar arguments give a float")

    def test_environment_variable_first(self):
        self.expect(self.scaling.candidate_paths() == [self.library], f"{self.scaling.ENV_VAR} is looked at first")


if __name__ == "__main__":
    run_tests()
