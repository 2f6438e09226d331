"""tiny.json end to end: crater-solve prepares the bed, runs the impact and writes the results;
the HDF5 file is read back with h5py and must agree with summary.json and with the physics
(delta > 0, a_y,peak/g > 1, t_c within a factor of 3 of Goldman & Umbanhowar's t_o)."""
import argparse
import json
import math
import pathlib
import re
import subprocess
import sys
import tempfile

import h5py
import numpy as np


def run_solver(binary_dir, spec, out_dir, *extra):
    solver = pathlib.Path(binary_dir) / "solver" / "crater-solve"
    return subprocess.run([str(solver), "--spec", str(spec), "--out", str(out_dir), *extra],
                          capture_output=True, text=True, timeout=900)


def check(condition, message):
    if not condition:
        raise AssertionError(message)
    print("ok:", message)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--source-dir", required=True)
    parser.add_argument("--binary-dir", required=True)
    args = parser.parse_args()
    spec_path = pathlib.Path(args.source_dir) / "deploy" / "scenes" / "tiny.json"
    spec = json.loads(spec_path.read_text())

    with tempfile.TemporaryDirectory() as tmp:
        out = pathlib.Path(tmp) / "run"
        proc = run_solver(args.binary_dir, spec_path, out)
        print(proc.stdout[-3000:])
        check(proc.returncode == 0, f"crater-solve exit code 0 (got {proc.returncode}: {proc.stderr})")
        summary = json.loads((out / "summary.json").read_text())
        for key in ["penetration_depth_m", "crater_diameter_m", "stopping_time_s", "rebound_m",
                    "peak_acceleration_g", "packing_fraction", "grains", "steps", "wall_seconds",
                    "particle_steps_per_second"]:
            check(key in summary, f"summary.json has {key}")

        # Physics of the impact (PHYSICS.md "What is measured").
        rho_p = spec["materials"]["projectile"]["density"]
        rho = spec["materials"]["grain"]["density"]
        d_p = spec["projectile"]["diameter"]
        t_o = (rho_p / rho) ** 0.25 * math.sqrt(d_p / (2 * 9.81))
        check(summary["penetration_depth_m"] > 0, f"delta = {summary['penetration_depth_m']:.4g} m > 0")
        check(summary["peak_acceleration_g"] > 1, f"a_y,peak/g = {summary['peak_acceleration_g']:.3g} > 1")
        t_c = summary["stopping_time_s"]
        check(t_o / 3 < t_c < 3 * t_o, f"t_c = {t_c:.4g} s within a factor 3 of t_o = {t_o:.4g} s")
        check(0.5 < summary["packing_fraction"] < 0.7, f"phi = {summary['packing_fraction']:.4f}")
        check(summary["crater_diameter_m"] > d_p, f"D_c = {summary['crater_diameter_m']:.4g} m > D_p")

        with h5py.File(out / "result.h5", "r") as f:
            check(list(f["h5md"].attrs["version"]) == [1, 1], "H5MD version 1.1")
            s = f["observables/summary"]
            for h5_key, json_key in [("penetration_depth", "penetration_depth_m"),
                                     ("crater_diameter", "crater_diameter_m"),
                                     ("stopping_time", "stopping_time_s"),
                                     ("rebound", "rebound_m"),
                                     ("peak_acceleration_g", "peak_acceleration_g")]:
                check(float(s[h5_key][()]) == summary[json_key], f"HDF5 {h5_key} equals summary")
            check(int(s["grains"][()]) == summary["grains"], "HDF5 grain count equals summary")
            pos = f["observables/projectile/position/value"]
            t = f["observables/projectile/position/time"][:]
            check(pos.shape[1] == 3 and pos.shape[0] == t.shape[0] > 100, f"kinematics {pos.shape}")
            check(pos.attrs["unit"] in ("m", b"m"), "position unit is m")
            y_bottom = pos[:, 1] - d_p / 2
            check(abs(-y_bottom[-1] - summary["penetration_depth_m"]) < 1e-3 * d_p,
                  "final projectile depth in the kinematics matches delta")
            theta = f["observables/granular_temperature_slice/value"]
            check(theta.ndim == 3 and theta.shape[0] >= 5, f"theta slices {theta.shape}")
            check(np.max(theta[1]) > 0, "the bed is agitated right after impact")
            bed_pos = f["particles/bed/position/value"]
            check(bed_pos.shape == (2, summary["grains"], 3), f"bed snapshots {bed_pos.shape}")
            spec_stored = f["parameters"].attrs.get("spec_json", None)
            if spec_stored is None:
                spec_stored = f["parameters/spec_json"][()]
            if isinstance(spec_stored, bytes):
                spec_stored = spec_stored.decode()
            check(json.loads(spec_stored) == spec, "the submitted spec is stored in /parameters")
        xmf = (out / "result.xmf").read_text()
        refs = set(re.findall(r"result\.h5:(/[^<\s]+)", xmf))
        check(len(refs) > 5, f"XDMF sidecar references {len(refs)} datasets")
        with h5py.File(out / "result.h5", "r") as f:
            missing = [r for r in refs if r not in f]
        check(not missing, f"every dataset the XDMF names exists (missing: {missing[:3]})")

        # The saved bed restarts the impact: same grains, same result to rounding at first.
        again = pathlib.Path(tmp) / "again"
        proc = run_solver(args.binary_dir, spec_path, again, "--bed", str(out / "bed.h5"))
        check(proc.returncode == 0, f"impact from the saved bed (exit {proc.returncode}: {proc.stderr})")
        with h5py.File(out / "result.h5", "r") as a, h5py.File(again / "result.h5", "r") as b:
            ya = a["observables/projectile/position/value"][:50, 1]
            yb = b["observables/projectile/position/value"][:50, 1]
            check(np.allclose(ya, yb, rtol=0, atol=1e-9 * d_p),
                  "an impact from the saved bed repeats the first samples")

        # A bad spec is refused with the field named and nothing written.
        bad = dict(spec)
        bad["projectile"] = dict(spec["projectile"], diameter=-0.01)
        bad_path = pathlib.Path(tmp) / "bad.json"
        bad_path.write_text(json.dumps(bad))
        proc = run_solver(args.binary_dir, bad_path, pathlib.Path(tmp) / "bad")
        check(proc.returncode == 2 and "projectile.diameter" in proc.stderr,
              f"bad spec refused naming the field: {proc.stderr.strip()}")
        check(not (pathlib.Path(tmp) / "bad" / "result.h5").exists(), "no result for a bad spec")
    print("1 passed, 0 failed")


if __name__ == "__main__":
    try:
        main()
    except AssertionError as e:
        print("FAILED:", e)
        print("0 passed, 1 failed")
        sys.exit(1)
