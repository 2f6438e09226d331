"""The angle-of-repose measurement (deploy/bench/repose_slope.py) on synthetic piles: grains
filling cones of known angle on a floor, with a rough surface (each column of grains starts at
a random height) and a few grains that rolled away on the floor beyond the foot. It must recover
tan(angle) within repose_slope.tolerance (one column's rise over the fit window) and must not
accept a cone 6 degrees steeper or shallower."""
import math
import pathlib
import sys

import numpy as np

from crater_test_support import CraterTestCase, run_tests

BOTTOM = -0.07  # m, the floor (a prepared bed's surface is at y = 0, its floor below)
D = 0.003  # m, lattice spacing, the grains' mean diameter


def synthetic_pile(angle_deg, radius, rng):
    """Centres and radii of grains (2.4-3.6 mm) filling the cone of the given angle and foot
    radius, in jittered lattice columns offset vertically at random, plus runaway grains."""
    slope = math.tan(math.radians(angle_deg))
    xs, rs = [], []
    steps = np.arange(-radius, radius + D, D)
    for gx in steps:
        for gz in steps:
            x, z = gx + rng.uniform(-0.25, 0.25) * D, gz + rng.uniform(-0.25, 0.25) * D
            height = slope * (radius - math.hypot(x, z))
            y = rng.uniform(0.0, D) - D
            while True:
                y += D
                r = 0.5 * D * rng.uniform(0.8, 1.2)
                if y + r > height:
                    break
                if y >= r:
                    xs.append((x, y + BOTTOM, z))
                    rs.append(r)
    for _ in range(200):  # single grains rolled out on the floor up to 25 mm beyond the foot
        rho, phi = radius + 0.025 * rng.uniform(), 2 * math.pi * rng.uniform()
        xs.append((rho * math.cos(phi), BOTTOM + 0.5 * D, rho * math.sin(phi)))
        rs.append(0.5 * D)
    return np.array(xs), np.array(rs)


class AngleOfReposeTest(CraterTestCase):
    def test_angle_of_repose(self):
        sys.path.insert(0, str(pathlib.Path(self.source_dir) / "deploy" / "bench"))
        import repose_slope

        rng = np.random.default_rng(17)
        for angle in (22.0, 31.0, 36.0):
            position, radius = synthetic_pile(angle, 0.06, rng)
            m = repose_slope.measure(position, radius, BOTTOM)
            mu = math.tan(math.radians(angle))
            tol = repose_slope.tolerance(mu, m["cell"], m["window"])
            print(f"angle {angle}: mu {m['mu']:.4f} (true {mu:.4f}, tolerance {tol:.4f}), "
                  f"foot {m['r_foot'] * 1e3:.1f} mm, {m['points']} surface points")
            self.expect(abs(m["mu"] - mu) <= tol, f"recovers tan({angle} deg) = {mu:.4f}: {m['mu']:.4f}")
            for wrong in (angle - 6.0, angle + 6.0):
                mu_wrong = math.tan(math.radians(wrong))
                self.expect(abs(m["mu"] - mu_wrong) > repose_slope.tolerance(mu_wrong, m["cell"], m["window"]),
                            f"a {angle} deg cone is not read as {wrong} deg")
            self.expect(0.035 < m["r_foot"] < 0.06, f"the foot lies inside the cone: {m['r_foot']:.4f} m")


if __name__ == "__main__":
    run_tests()
