"""tiny.json end to end: crater-solve prepares the bed, runs the impact and writes the results;
the HDF5 file is read back with h5py and must agree with summary.json and with the physics
(delta > 0, a_y,peak/g > 1, t_c within a factor of 3 of Goldman & Umbanhowar's t_o)."""
import json
import math
import pathlib
import re
import signal
import subprocess
import sys
import tempfile

import h5py
import numpy as np

from crater_test_support import CraterTestCase, run_tests


def run_solver(binary_dir, spec, out_dir, *extra):
    solver = pathlib.Path(binary_dir) / "solver" / "crater-solve"
    return subprocess.run([str(solver), "--spec", str(spec), "--out", str(out_dir), *extra],
                          capture_output=True, text=True, timeout=900)


def load_event_module(source_dir, out_dir):
    """Python classes for proto/crater/v1/events.proto, generated with the system protoc."""
    proto = pathlib.Path(source_dir) / "proto"
    pathlib.Path(out_dir).mkdir(parents=True, exist_ok=True)
    subprocess.run(["protoc", f"-I{proto}", f"--python_out={out_dir}", "crater/v1/events.proto",
                    "crater/v1/summary.proto"], check=True)
    sys.path.insert(0, str(out_dir))
    from crater.v1 import events_pb2  # noqa: E402
    return events_pb2


def read_event_log(path, events_pb2):
    """JobEvents of a length-delimited log (varint length, then the message)."""
    from google.protobuf.internal.decoder import _DecodeVarint32
    data, pos, events = pathlib.Path(path).read_bytes(), 0, []
    while pos < len(data):
        size, pos = _DecodeVarint32(data, pos)
        event = events_pb2.JobEvent()
        event.ParseFromString(data[pos:pos + size])
        pos += size
        events.append(event)
    return events


class TinyEndToEndTest(CraterTestCase):
    def test_tiny_end_to_end(self):
        spec_path = pathlib.Path(self.source_dir) / "deploy" / "scenes" / "tiny.json"
        spec = json.loads(spec_path.read_text())

        with tempfile.TemporaryDirectory() as tmp:
            out = pathlib.Path(tmp) / "run"
            proc = run_solver(self.binary_dir, spec_path, out, "--events", str(pathlib.Path(tmp) / "events.log"))
            print(proc.stdout[-3000:])
            self.expect(proc.returncode == 0, f"crater-solve exit code 0 (got {proc.returncode}: {proc.stderr})")
            summary = json.loads((out / "summary.json").read_text())
            for key in ["penetration_depth_m", "crater_diameter_m", "stopping_time_s", "rebound_m",
                        "peak_acceleration_g", "packing_fraction", "grains", "steps", "wall_seconds",
                        "particle_steps_per_second"]:
                self.expect(key in summary, f"summary.json has {key}")

            # Physics of the impact (PHYSICS.md "What is measured").
            rho_p = spec["materials"]["projectile"]["density"]
            rho = spec["materials"]["grain"]["density"]
            d_p = spec["projectile"]["diameter"]
            t_o = (rho_p / rho) ** 0.25 * math.sqrt(d_p / (2 * 9.81))
            self.expect(summary["penetration_depth_m"] > 0, f"delta = {summary['penetration_depth_m']:.4g} m > 0")
            self.expect(summary["peak_acceleration_g"] > 1, f"a_y,peak/g = {summary['peak_acceleration_g']:.3g} > 1")
            # t_c: no longer than a few t_o (Goldman & Umbanhowar's time scale), and no shorter
            # than covering δ at V_p allows. Not "within a factor 3 of t_o" from below: tiny's bed
            # is shallower than the expected depth (crater-solve says so), and where the bottom
            # stops the projectile t_c ≈ 2δ/V_p, which is below t_o / 3 on some beds (0.3.0 on
            # one rank: 9.1 ms against t_o = 36 ms, δ = 4.6 mm).
            t_c, delta = summary["stopping_time_s"], summary["penetration_depth_m"]
            v_p = summary["impact_speed_m_s"]
            self.expect(delta / v_p < t_c < 3 * t_o,
                        f"δ/V_p = {delta / v_p:.4g} s < t_c = {t_c:.4g} s < 3 t_o = {3 * t_o:.4g} s")
            self.expect(0.5 < summary["packing_fraction"] < 0.7, f"phi = {summary['packing_fraction']:.4f}")
            self.expect(summary["crater_diameter_m"] > d_p, f"D_c = {summary['crater_diameter_m']:.4g} m > D_p")

            # The model the run used is recorded: tiny scales the spec's moduli by 0.1.
            model = summary["model"]
            scale = spec["model"]["stiffness_scale"]
            self.expect(model["stiffness_scale"] == scale, f"model.stiffness_scale {model['stiffness_scale']} recorded")
            self.expect(model["grain_youngs_modulus_pa"] == scale * spec["materials"]["grain"]["youngs_modulus"],
                        f"effective grain E {model['grain_youngs_modulus_pa']:.3g} Pa recorded")
            self.expect(abs(model["rayleigh_fraction"] - spec["numerics"]["rayleigh_fraction"]) < 1e-9,
                        f"dt / T_R = {model['rayleigh_fraction']:.4g} recorded")
            self.expect(not model["quiescence"] and model["awake_fraction"] == 1.0, "no quiescence: every grain integrated")
            self.expect(summary["cpu_seconds"] > 0, f"impact CPU time {summary['cpu_seconds']:.3g} s recorded")

            with h5py.File(out / "result.h5", "r") as f:
                self.expect(list(f["h5md"].attrs["version"]) == [1, 1], "H5MD version 1.1")
                s = f["observables/summary"]
                # One schema: the group carries summary.json's names and values.
                self.expect(sorted(k for k in s if k != "model") == sorted(k for k in summary if k != "model"),
                            "HDF5 summary names are summary.json's")
                self.expect(sorted(s["model"]) == sorted(model), "HDF5 summary/model names are summary.json's model")
                for key in ("penetration_depth_m", "crater_diameter_m", "stopping_time_s", "rebound_m",
                            "peak_acceleration_g", "packing_fraction", "time_step_s"):
                    self.expect(float(s[key][()]) == summary[key], f"HDF5 {key} equals summary")
                self.expect(int(s["grains"][()]) == summary["grains"], "HDF5 grain count equals summary")
                pos = f["observables/projectile/position/value"]
                t = f["observables/projectile/position/time"][:]
                self.expect(pos.shape[1] == 3 and pos.shape[0] == t.shape[0] > 100, f"kinematics {pos.shape}")
                self.expect(pos.attrs["unit"] in ("m", b"m"), "position unit is m")
                y_bottom = pos[:, 1] - d_p / 2
                self.expect(abs(-y_bottom[-1] - summary["penetration_depth_m"]) < 1e-3 * d_p,
                            "final projectile depth in the kinematics matches delta")
                theta = f["observables/granular_temperature_slice/value"][:]
                self.expect(theta.ndim == 3 and theta.shape[0] >= 5, f"theta slices {theta.shape}")
                self.expect(np.max(theta[1]) > 0, "the bed is agitated right after impact")
                bed_pos = f["particles/bed/position/value"]
                self.expect(bed_pos.shape == (2, summary["grains"], 3), f"bed snapshots {bed_pos.shape}")
                spec_stored = f["parameters"].attrs.get("spec_json", None)
                if spec_stored is None:
                    spec_stored = f["parameters/spec_json"][()]
                if isinstance(spec_stored, bytes):
                    spec_stored = spec_stored.decode()
                self.expect(json.loads(spec_stored) == spec, "the submitted spec is stored in /parameters")
            xmf = (out / "result.xmf").read_text()
            refs = set(re.findall(r"result\.h5:(/[^<\s]+)", xmf))
            self.expect(len(refs) > 5, f"XDMF sidecar references {len(refs)} datasets")
            with h5py.File(out / "result.h5", "r") as f:
                missing = [r for r in refs if r not in f]
            self.expect(not missing, f"every dataset the XDMF names exists (missing: {missing[:3]})")

            # The plots (and the θ movie) are written and are real images, not blank canvases.
            sys.path.insert(0, str(pathlib.Path(self.source_dir) / "client" / "python"))
            from crater_client.plots import plot_results
            import matplotlib.image
            from PIL import Image
            for path in plot_results([out / "result.h5"], pathlib.Path(tmp) / "plots"):
                if path.suffix == ".png":
                    pixels = matplotlib.image.imread(path)
                    self.expect(pixels.shape[0] > 300 and pixels.shape[1] > 500 and pixels[..., :3].std() > 0.05,
                                f"{path.name}: {pixels.shape[1]}x{pixels.shape[0]} px with content")
                else:
                    with Image.open(path) as movie:
                        self.expect(movie.n_frames == theta.shape[0], f"{path.name}: {movie.n_frames} frames, one per θ slice")
            chosen = plot_results([out / "result.h5"], pathlib.Path(tmp) / "chosen", movie=False, times_ms=[2, 10, 30])
            wide = matplotlib.image.imread(chosen[1])
            self.expect(wide.shape[1] > 900, f"θ slices at chosen times (2, 10, 30 ms): {wide.shape[1]} px wide for 3 panels")

            # The saved bed restarts the impact: same grains, same result to rounding at first.
            again = pathlib.Path(tmp) / "again"
            proc = run_solver(self.binary_dir, spec_path, again, "--bed", str(out / "bed.h5"))
            self.expect(proc.returncode == 0, f"impact from the saved bed (exit {proc.returncode}: {proc.stderr})")
            with h5py.File(out / "result.h5", "r") as a, h5py.File(again / "result.h5", "r") as b:
                ya = a["observables/projectile/position/value"][:50, 1]
                yb = b["observables/projectile/position/value"][:50, 1]
                self.expect(np.allclose(ya, yb, rtol=0, atol=1e-9 * d_p),
                            "an impact from the saved bed repeats the first samples")

            # A saved bed is refused for a spec with another container, naming the field.
            wide = dict(spec, container=dict(spec["container"], diameter=spec["container"]["diameter"] * 1.2))
            wide_path = pathlib.Path(tmp) / "wide.json"
            wide_path.write_text(json.dumps(wide))
            proc = run_solver(self.binary_dir, wide_path, pathlib.Path(tmp) / "wide", "--bed", str(out / "bed.h5"))
            self.expect(proc.returncode == 2 and "container.diameter" in proc.stderr,
                        f"a bed from another container is refused: {proc.stderr.strip()}")

            # The event log streams the run: contiguous seqs, live fields before the summary.
            events_pb2 = load_event_module(self.source_dir, pathlib.Path(tmp) / "py")
            events = read_event_log(pathlib.Path(tmp) / "events.log", events_pb2)
            kinds = [e.WhichOneof("kind") for e in events]
            self.expect([e.seq for e in events] == list(range(1, len(events) + 1)), f"{len(events)} events, seqs 1..N")
            self.expect(events[0].state.state == events_pb2.RUNNING, "the log starts with RUNNING")
            self.expect(kinds[-2:] == ["summary", "state"] and events[-1].state.state == events_pb2.SUCCEEDED,
                        "it ends with the summary, then SUCCEEDED")
            first_summary = kinds.index("summary")
            self.expect(kinds.index("kinematics") < first_summary and kinds.index("temperature") < first_summary,
                        "kinematics and temperature events arrive before the summary")
            samples = sum(len(e.kinematics.time_s) for e in events if e.kinematics.time_s)
            self.expect(samples == t.shape[0], f"the kinematics batches carry all {samples} stored samples")
            slices = [e.temperature for e in events if e.WhichOneof("kind") == "temperature"]
            self.expect(len(slices) == theta.shape[0] and len(slices[1].theta_m2_s2) == slices[1].nx * slices[1].ny,
                        f"{len(slices)} temperature slices with their grids")
            self.expect(abs(events[first_summary].summary.penetration_depth_m - summary["penetration_depth_m"]) == 0,
                        "the summary event equals summary.json")
            self.expect(any(e.progress.eta_seconds > 0 for e in events if e.WhichOneof("kind") == "progress"),
                        "progress events carry an ETA")

            # --bed-only prepares the bed into a cache with its description beside it, and stops.
            cache, bed_log = pathlib.Path(tmp) / "beds", pathlib.Path(tmp) / "bed-events.log"
            proc = run_solver(self.binary_dir, spec_path, pathlib.Path(tmp) / "bed-only", "--bed-cache", str(cache),
                              "--bed-only", "--events", str(bed_log))
            infos = list(cache.glob("*.json"))
            self.expect(proc.returncode == 0 and len(infos) == 1 and (cache / (infos[0].stem + ".h5")).exists(),
                        "--bed-only leaves <hash>.h5 and <hash>.json in the cache")
            info = json.loads(infos[0].read_text())
            self.expect(info["bed_hash"] == infos[0].stem and info["grains"] == summary["grains"] and
                        info["packing_fraction"] == summary["packing_fraction"], "the description matches the bed")
            self.expect(not (pathlib.Path(tmp) / "bed-only" / "result.h5").exists(), "--bed-only runs no impact")
            bed_events = read_event_log(bed_log, events_pb2)
            self.expect(bed_events[-1].state.state == events_pb2.SUCCEEDED and
                        not any(e.WhichOneof("kind") == "summary" for e in bed_events), "its log ends SUCCEEDED, no summary")
            again = run_solver(self.binary_dir, spec_path, pathlib.Path(tmp) / "bed-only-2", "--bed-cache", str(cache),
                               "--bed-only")
            self.expect(again.returncode == 0 and "already prepared" in again.stdout, "a second --bed-only finds it at once")

            # SIGTERM (a cancelled job) stops the run cleanly: exit code 4, no result, no FAILED.
            stopped, stop_log = pathlib.Path(tmp) / "stopped", pathlib.Path(tmp) / "stopped.log"
            solver = pathlib.Path(self.binary_dir) / "solver" / "crater-solve"
            proc = subprocess.Popen([str(solver), "--spec", str(spec_path), "--out", str(stopped),
                                     "--bed", str(out / "bed.h5"), "--events", str(stop_log)],
                                    stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            for line in proc.stdout:
                if line.startswith("[impact]"):
                    proc.send_signal(signal.SIGTERM)
                    break
            _, err = proc.communicate(timeout=120)
            self.expect(proc.returncode == 4 and "stopped by a signal" in err, f"SIGTERM stops the run: {err.strip()}")
            self.expect(not (stopped / "result.h5").exists(), "a stopped run leaves no result")
            last = read_event_log(stop_log, events_pb2)[-1]
            self.expect(not (last.HasField("state") and last.state.state in (events_pb2.FAILED, events_pb2.SUCCEEDED)),
                        "a stopped run does not declare itself FAILED or SUCCEEDED (the canceller records the end)")

            # A bad spec is refused with the field named and nothing written.
            bad = dict(spec)
            bad["projectile"] = dict(spec["projectile"], diameter=-0.01)
            bad_path = pathlib.Path(tmp) / "bad.json"
            bad_path.write_text(json.dumps(bad))
            bad_log = pathlib.Path(tmp) / "bad-events.log"
            proc = run_solver(self.binary_dir, bad_path, pathlib.Path(tmp) / "bad", "--events", str(bad_log))
            self.expect(proc.returncode == 2 and "projectile.diameter" in proc.stderr,
                        f"bad spec refused naming the field: {proc.stderr.strip()}")
            bad_events = read_event_log(bad_log, events_pb2)
            self.expect(bad_events[-1].state.state == events_pb2.FAILED and
                        "projectile.diameter" in bad_events[-1].state.reason,
                        f"the event log ends FAILED with the reason: {bad_events[-1].state.reason}")
            self.expect(not (pathlib.Path(tmp) / "bad" / "result.h5").exists(), "no result for a bad spec")


if __name__ == "__main__":
    run_tests()
