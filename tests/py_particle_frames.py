"""outputs.frame_interval: a tiny impact with periodic particle frames stores the frame at t = 0,
one at the first step at or after each multiple of the interval, and the last state, in the H5MD
series /particles/bed (read back with h5py), and its XDMF sidecar lists every one of them at its
own time. A negative or too small interval is refused before anything runs, naming the field and
its allowed range.

usage: py_particle_frames.py --source-dir REPO --binary-dir BUILD
"""
import json
import pathlib
import subprocess
import tempfile
import xml.etree.ElementTree as ET

import h5py
import numpy as np

from crater_test_support import CraterTestCase, run_tests

INTERVAL = 5e-3  # s
MAX_TIME = 0.02  # s: frames at 0, 5, 10, 15 and 20 ms (the last may be the final state)
SLACK = 1e-12  # s, the frame trigger's allowance for a time summed step by step


def run_solver(binary_dir, spec, work, name):
    spec_path = pathlib.Path(work) / f"{name}.json"
    spec_path.write_text(json.dumps(spec))
    return subprocess.run([str(pathlib.Path(binary_dir) / "solver" / "crater-solve"), "--spec", str(spec_path),
                           "--out", str(pathlib.Path(work) / name)], capture_output=True, text=True, timeout=900)


def periodic_times(t_end):
    """0 and each k INTERVAL (k ≥ 1) up to t_end: a frame is stored at the first step at or after
    each."""
    k_max = int(np.floor((t_end + SLACK) / INTERVAL))
    return [0.0] + [k * INTERVAL for k in range(1, k_max + 1)]


def grain_grids(xmf_path):
    """(time, frame index) of each grid in the XDMF's grains collection."""
    root = ET.parse(xmf_path).getroot()
    collection = next(g for g in root.iter("Grid") if g.get("Name") == "grains")
    grids = []
    for grid in collection.findall("Grid"):
        time = float(grid.find("Time").get("Value"))
        items = [d.text.strip() for d in grid.iter("DataItem") if d.text and "/xdmf/grains/frame_" in d.text]
        frames = {int(text.split("/xdmf/grains/frame_")[1].split("/")[0]) for text in items}
        grids.append((time, frames))
    return grids


class ParticleFramesTest(CraterTestCase):
    def spec(self, **outputs):
        spec = json.loads((pathlib.Path(self.source_dir) / "deploy" / "scenes" / "tiny.json").read_text())
        spec["stop"]["max_time"] = MAX_TIME
        spec["outputs"].update(outputs)
        return spec

    def test_frames_in_h5md_and_xdmf(self):
        with tempfile.TemporaryDirectory() as tmp:
            proc = run_solver(self.binary_dir, self.spec(frame_interval=INTERVAL), tmp, "run")
            self.assertEqual(proc.returncode, 0, f"crater-solve failed: {proc.stderr[-2000:]}")
            out = pathlib.Path(tmp) / "run"
            summary = json.loads((out / "summary.json").read_text())
            t_end, dt, grains = summary["simulated_time_s"], summary["time_step_s"], summary["grains"]
            with h5py.File(out / "result.h5", "r") as f:
                series = f["particles/bed/position"]
                times, steps = series["time"][:], series["step"][:]
                shape = series["value"].shape
                velocity_shape = f["particles/bed/velocity/value"].shape
                finite = bool(np.all(np.isfinite(series["value"][:])))
            periodic = periodic_times(t_end)
            # The last step is itself a periodic frame when the step before it came before k INTERVAL.
            final_is_periodic = len(periodic) > 1 and t_end - dt + SLACK < periodic[-1]
            n = len(periodic) + (0 if final_is_periodic else 1)
            print(f"t_end {t_end:.6f} s, dt {dt:.3g} s: frames at {np.round(times, 6).tolist()}, steps {steps.tolist()}")
            self.expect(len(times) == n and shape == (n, grains, 3) and velocity_shape == shape,
                        f"{n} frames of {grains} grains (interval {INTERVAL} s to {t_end:.4f} s): shape {shape}")
            self.expect(finite, "every stored position is finite")
            self.expect(times[0] == 0.0 and steps[0] == 0, "the first frame is the state at t = 0")
            for k, want in enumerate(periodic[1:], start=1):
                self.expect(-SLACK <= times[k] - want < dt,
                            f"frame {k} at the first step at or after {want:.3f} s: t = {times[k]:.6f} s")
            self.expect(abs(times[-1] - t_end) < 1e-12 and np.all(np.diff(steps) > 0),
                        f"the last frame is the final state (t = {times[-1]:.6f} s), steps increase, none twice")
            grids = grain_grids(out / "result.xmf")
            listed = set().union(*(frames for _, frames in grids))
            self.expect(listed == set(range(n)), f"the XDMF's grains collection references frames {sorted(listed)}")
            at_own_time = {k for k in range(n) if any(abs(t - times[k]) < 1e-9 and frames == {k} for t, frames in grids)}
            self.expect(at_own_time == set(range(n)), "each frame has a grid at its own time (ParaView plays them)")

    def test_bad_interval_is_refused(self):
        with tempfile.TemporaryDirectory() as tmp:
            for name, value in [("negative", -1e-3), ("too_small", 1e-6), ("too_large", 2 * MAX_TIME)]:
                proc = run_solver(self.binary_dir, self.spec(frame_interval=value), tmp, name)
                self.expect(proc.returncode == 2 and "outputs.frame_interval" in proc.stderr
                            and "must be in [2e-05, 0.02] s" in proc.stderr and "0: off" in proc.stderr,
                            f"frame_interval {value} refused, naming the field and range: {proc.stderr.strip()}")
                self.expect(not (pathlib.Path(tmp) / name / "result.h5").exists(), f"{name}: nothing written")


if __name__ == "__main__":
    run_tests()
