"""projectile.impact_point: tiny.json struck 6 mm off the container's axis. The projectile must
come down there (its final x, z within a mean grain diameter of the point) and the crater with
it: the depression of the stored height maps is centred on the point, and the stored azimuthal
profile is taken about the projectile's final position. An impact at the axis would put both
about 6 mm away, more than two grain diameters."""
import json
import pathlib
import subprocess
import tempfile

import h5py
import numpy as np

from crater_test_support import CraterTestCase, run_tests

OFFSET_X = 0.006  # m


class ImpactPointTest(CraterTestCase):
    def test_impact_point(self):
        source, binary = pathlib.Path(self.source_dir), pathlib.Path(self.binary_dir)
        spec = json.loads((source / "deploy" / "scenes" / "tiny.json").read_text())
        spec["projectile"]["impact_point"] = {"x": OFFSET_X, "z": 0.0}
        spec["stop"]["max_time"] = 0.04
        sizes = spec["size_distribution"]
        d_mean = sum(c["diameter"] * c["count"] for c in sizes) / sum(c["count"] for c in sizes)

        with tempfile.TemporaryDirectory() as tmp:
            spec_path, out = pathlib.Path(tmp) / "spec.json", pathlib.Path(tmp) / "run"
            spec_path.write_text(json.dumps(spec))
            proc = subprocess.run([str(binary / "solver" / "crater-solve"), "--spec", str(spec_path),
                                   "--out", str(out)], capture_output=True, text=True, timeout=900)
            self.expect(proc.returncode == 0, f"crater-solve exit code 0 (got {proc.returncode}: {proc.stderr[-2000:]})")
            summary = json.loads((out / "summary.json").read_text())
            self.expect(summary["penetration_depth_m"] > 0, f"delta = {summary['penetration_depth_m']:.4g} m > 0")
            with h5py.File(out / "result.h5", "r") as f:
                position = f["observables/projectile/position/value"]
                first, last = position[0], position[-1]
                self.expect(abs(first[0] - OFFSET_X) < 1e-9 and abs(first[2]) < 1e-9,
                            f"the projectile starts above the point: x = {first[0]:.5f} m, z = {first[2]:.5f} m")
                miss = float(np.hypot(last[0] - OFFSET_X, last[2]))
                self.expect(miss < d_mean, f"it comes to rest {miss * 1e3:.2f} mm from the point (< d = {d_mean * 1e3:.2f} mm)")
                centre = f["observables/crater_profile/centre"][:]
                self.expect(np.allclose(centre, [last[0], last[2]], rtol=0, atol=1e-12),
                            f"the azimuthal profile is taken about the projectile's final x, z {centre}")
                maps = f["observables/height_map"]
                drop = maps["initial"][:] - maps["final"][:]  # > 0 where the surface sank
                nz, nx = drop.shape
                cell = float(maps.attrs["cell_size"])
                x = float(maps.attrs["origin"][0]) + (np.arange(nx) + 0.5) * cell
                z = float(maps.attrs["origin"][1]) + (np.arange(nz) + 0.5) * cell
                xx, zz = np.meshgrid(x, z)
                # Cells that sank by more than a grain radius: the crater, not rearranged grains.
                sank = np.nan_to_num(drop, nan=0.0)
                weight = np.where(sank > 0.5 * d_mean, sank, 0.0)
                self.expect(weight.sum() > 0, f"{int((weight > 0).sum())} cells sank by more than d/2")
                cx, cz = (weight * xx).sum() / weight.sum(), (weight * zz).sum() / weight.sum()
                off = float(np.hypot(cx - OFFSET_X, cz))
                self.expect(off < d_mean, f"the crater's depression is centred at ({cx * 1e3:.2f}, {cz * 1e3:.2f}) mm, "
                                          f"{off * 1e3:.2f} mm from the point (< d)")


if __name__ == "__main__":
    run_tests()
