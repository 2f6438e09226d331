"""Checkpoints and crater-solve --resume (issue 28): a tiny impact whose whole process tree is
SIGKILLed mid-impact, after at least two checkpoints, and resumed from the directory gives the
uninterrupted run's summary.json and result.h5 to the last bit on the same rank count (1, and 2
under mpirun), except the fields that measure time. Resumed on 2 ranks after 1, and on 1 after 2,
the run differs by round-off, which the granular impact amplifies; its observables stay within 3
bed-to-bed standard deviations of tiny (docs/parallel.md) of the uninterrupted run. A corrupt newest checkpoint is detected by its checksum and
the previous one used (the result is again bit-identical); with both bad the resume fails,
naming each file and its fault. A stop signal (SIGTERM to the solver, SIGUSR1 to mpirun on 2
ranks) writes a checkpoint at the step it stops, exits 4, and resumes to the same bits. With
--events, the resumed run appends to the job's log,
continuing its sequence numbers, and streams only what the log lacks: the log holds the
uninterrupted run's projectile samples, θ slices and progress steps, each once.

usage: py_checkpoint_resume.py --source-dir REPO --binary-dir BUILD
"""
import json
import os
import pathlib
import shutil
import signal
import subprocess
import tempfile
import time

import h5py
import numpy as np

from crater_test_support import CraterTestCase, run_tests
from py_tiny_end_to_end import load_event_module, read_event_log

MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
           "OMPI_MCA_rmaps_base_oversubscribe": "1"}
INTERVAL = 0.3  # wall s between checkpoints: several during tiny's impact
# Fields that measure time or name the build (as deploy/bench/identical_results.sh).
TIMED = {"wall_seconds", "preparation_wall_seconds", "particle_steps_per_second", "cpu_seconds",
         "compute_imbalance", "engine_version"}
# tiny's bed-to-bed standard deviations over five beds (docs/parallel.md): δ, D_0 in m, a_y in g.
SPREAD = {"penetration_depth_m": 0.41e-3, "crater_diameter_zero_m": 1.9e-3, "peak_acceleration_g": 1.3}


def flat(d, prefix=""):
    for k, v in d.items():
        if isinstance(v, dict):
            yield from flat(v, prefix + k + ".")
        else:
            yield prefix + k, v


def untimed_summary(out):
    fields = dict(flat(json.loads((out / "summary.json").read_text())))
    return {k: v for k, v in fields.items() if k.split(".")[-1] not in TIMED}


def datasets(out):
    """Every dataset of result.h5 but the timed ones, as bytes (strings as text)."""
    found = {}

    def visit(name, obj):
        if not isinstance(obj, h5py.Dataset) or name.split("/")[-1] in TIMED:
            return
        value = obj[()]
        if isinstance(value, np.ndarray) and value.dtype == object:
            found[name] = [str(v) for v in value.ravel()]
        else:
            found[name] = np.asarray(value).tobytes()

    with h5py.File(out / "result.h5", "r") as f:
        f.visititems(visit)
    return found


class CheckpointResumeTest(CraterTestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.work = pathlib.Path(cls.tmp.name)
        cls.solver = str(pathlib.Path(cls.binary_dir) / "solver" / "crater-solve")
        spec = json.loads((pathlib.Path(cls.source_dir) / "deploy/scenes/tiny.json").read_text())
        spec["numerics"]["checkpoint_interval"] = INTERVAL
        cls.spec = cls.work / "tiny.json"
        cls.spec.write_text(json.dumps(spec))
        bed = cls.run_solver(1, ["--spec", str(cls.spec), "--out", str(cls.work / "bed"), "--bed-only"])
        assert bed.returncode == 0, bed.stdout + bed.stderr
        cls.bed = cls.work / "bed" / "bed.h5"
        cls.references = {}

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    @classmethod
    def command(cls, ranks, args):
        prefix = ["mpirun", "-n", str(ranks)] if ranks > 1 else []
        return prefix + [cls.solver] + args

    @classmethod
    def run_solver(cls, ranks, args):
        return subprocess.run(cls.command(ranks, args), capture_output=True, text=True, timeout=900,
                              env={**os.environ, **MPI_ENV})

    def reference(self, ranks):
        """The uninterrupted run on `ranks` ranks (once per class)."""
        if ranks not in self.references:
            out = self.work / f"reference-{ranks}"
            out.mkdir()
            done = self.run_solver(ranks, ["--spec", str(self.spec), "--out", str(out), "--bed", str(self.bed),
                                           "--events", str(out / "events.log")])
            self.assertEqual(done.returncode, 0, done.stdout + done.stderr)
            self.references[ranks] = out
        return self.references[ranks]

    def killed_run(self, ranks, name, extra=()):
        """A run SIGKILLed (mpirun and its ranks: the process group) once two checkpoints exist."""
        out = self.work / name
        out.mkdir()
        process = subprocess.Popen(self.command(ranks, ["--spec", str(self.spec), "--out", str(out),
                                                        "--bed", str(self.bed), *extra]),
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                   env={**os.environ, **MPI_ENV}, start_new_session=True)
        deadline = time.monotonic() + 600
        while len(list(out.glob("checkpoint-*.h5"))) < 2 and time.monotonic() < deadline:
            self.assertIsNone(process.poll(), "the run ended before its second checkpoint")
            time.sleep(0.05)
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()
        self.assertFalse((out / "summary.json").exists(), "killed before the end")
        return out

    def resume(self, ranks, out, extra=()):
        done = self.run_solver(ranks, ["--resume", str(out), *extra])
        self.assertEqual(done.returncode, 0, done.stdout + done.stderr)
        self.assertIn("resumed from step", done.stdout)
        return done

    def expect_identical(self, reference, resumed, what):
        ref, new = untimed_summary(reference), untimed_summary(resumed)
        differing = sorted(k for k in set(ref) | set(new) if ref.get(k) != new.get(k))
        self.expect(not differing, f"{what}: summary.json's {len(ref)} untimed fields identical "
                                   f"(differing: {differing})")
        ref_sets, new_sets = datasets(reference), datasets(resumed)
        differing = sorted(k for k in set(ref_sets) | set(new_sets) if ref_sets.get(k) != new_sets.get(k))
        self.expect(not differing, f"{what}: result.h5's {len(ref_sets)} untimed datasets identical "
                                   f"(differing: {differing})")
        self.expect(not list(resumed.glob("checkpoint-*.h5")), f"{what}: checkpoints removed at the end")

    def test_same_rank_count_is_bit_identical(self):
        for ranks in (1, 2):
            out = self.killed_run(ranks, f"killed-{ranks}")
            kept = sorted(out.glob("checkpoint-*.h5"))
            self.expect(len(kept) == 2, f"{ranks} rank(s): the two newest checkpoints kept, got {len(kept)}")
            done = self.resume(ranks, out)
            step = int(done.stdout.split("resumed from step ")[1].split()[0])
            steps = json.loads((out / "summary.json").read_text())["steps"]
            self.expect(0 < step < steps, f"{ranks} rank(s): resumed mid-impact, step {step} of {steps}")
            self.expect_identical(self.reference(ranks), out, f"{ranks} rank(s), killed and resumed")

    def test_event_log_reads_as_one_run(self):
        events_pb2 = load_event_module(self.source_dir, self.work / "py")
        out = self.killed_run(1, "logged", ["--events", str(self.work / "logged.log")])
        self.resume(1, out, ["--events", str(self.work / "logged.log")])
        events = read_event_log(self.work / "logged.log", events_pb2)
        self.expect([e.seq for e in events] == list(range(1, len(events) + 1)),
                    f"seq runs 1..{len(events)} without a gap or a repeat across the resume")
        self.expect(events[-1].state.state == events_pb2.SUCCEEDED, "the log ends SUCCEEDED")
        resumed = [e for e in events if e.HasField("progress") and "resumed from step" in e.progress.message]
        self.expect(len(resumed) == 1, "one progress event says where the run resumed")
        reference = read_event_log(self.reference(1) / "events.log", events_pb2)

        def samples(log):
            return [(s, t) for e in log if e.HasField("kinematics") for s, t in zip(e.kinematics.step, e.kinematics.time_s)]

        def slices(log):
            return [(e.temperature.step, tuple(e.temperature.theta_m2_s2)) for e in log if e.HasField("temperature")]

        def impact_progress(log):
            return [e.progress.step for e in log if e.HasField("progress") and e.progress.phase == "impact"
                    and "resumed" not in e.progress.message]

        self.expect(samples(events) == samples(reference),
                    f"the projectile samples streamed are the uninterrupted run's, each once ({len(samples(events))})")
        self.expect(slices(events) == slices(reference), f"so are the θ slices ({len(slices(events))})")
        self.expect(impact_progress(events) == impact_progress(reference), "and the progress steps")

    def stopped_by_signal(self, ranks, sig, name):
        """A run sent `sig` (to crater-solve, or to mpirun) once it has a checkpoint: it writes one
        more, at the step it stops, and exits 4 with no result; resumed, it is the uninterrupted run."""
        out = self.work / name
        out.mkdir()
        process = subprocess.Popen(self.command(ranks, ["--spec", str(self.spec), "--out", str(out),
                                                        "--bed", str(self.bed)]),
                                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                   env={**os.environ, **MPI_ENV})
        while not list(out.glob("checkpoint-*.h5")) and process.poll() is None:
            time.sleep(0.05)
        process.send_signal(sig)
        _, stderr = process.communicate(timeout=600)
        what = f"{sig.name} on {ranks} rank(s)"
        self.expect(process.returncode == 4, f"{what}: exit code 4 (stopped), got {process.returncode}")
        self.assertIn("checkpoint at step ", stderr)
        step = int(stderr.split("checkpoint at step ")[1].split()[0])
        newest = sorted(out.glob("checkpoint-*.h5"))[-1]
        self.expect(newest.name == f"checkpoint-{step:012d}.h5",
                    f"{what}: the newest checkpoint {newest.name} is the one taken on the signal (step {step})")
        self.expect(not (out / "summary.json").exists(), f"{what}: no result")
        self.resume(ranks, out)
        self.expect_identical(self.reference(ranks), out, f"stopped by {what} and resumed")

    def test_sigterm_checkpoints_then_stops(self):
        self.stopped_by_signal(1, signal.SIGTERM, "terminated")

    def test_sigusr1_to_mpirun_checkpoints_then_stops(self):
        # The signal a multi-rank job is stopped with (craterd's local launcher sends it): mpirun
        # forwards it to every rank at once.
        self.stopped_by_signal(2, signal.SIGUSR1, "usr1-through-mpirun")

    def test_other_rank_count_within_bed_spread(self):
        for before, after in ((1, 2), (2, 1)):
            what = f"{before} rank(s) then {after}"
            out = self.killed_run(before, f"killed-{before}-resumed-on-{after}")
            self.resume(after, out)
            reference = self.reference(before)
            self.expect(untimed_summary(out) != untimed_summary(reference),
                        f"{what}: the run differs by round-off (the grains were shared out anew)")
            ref = json.loads((reference / "summary.json").read_text())
            new = json.loads((out / "summary.json").read_text())
            for name, sigma in SPREAD.items():
                a, b = ref[name], new[name]
                self.expect(abs(a - b) <= 3 * sigma,
                            f"{what}: {name} {b:.5g} within 3 bed-to-bed std. dev. ({3 * sigma:.3g}) "
                            f"of the uninterrupted {before}-rank run's {a:.5g}")

    def test_corrupt_checkpoints(self):
        out = self.killed_run(1, "corrupt")
        older, newest = sorted(out.glob("checkpoint-*.h5"))
        both_bad = self.work / "both-bad"
        shutil.copytree(out, both_bad)
        data = bytearray(newest.read_bytes())
        data[len(data) // 2] ^= 0xFF  # one flipped bit pattern in the middle of the grains
        newest.write_bytes(bytes(data))
        done = self.resume(1, out)
        self.expect(f"skipped cannot load checkpoint '{newest}'" in done.stdout and "checksum mismatch" in done.stdout,
                    "the corrupt newest checkpoint is reported and skipped")
        self.expect(f"of {older.name}" in done.stdout, "the previous checkpoint is used")
        self.expect_identical(self.reference(1), out, "resumed from the older checkpoint")

        files = sorted(both_bad.glob("checkpoint-*.h5"))
        files[0].write_bytes(files[0].read_bytes()[: files[0].stat().st_size // 3])  # truncated
        data = bytearray(files[1].read_bytes())
        data[-100] ^= 0x01
        files[1].write_bytes(bytes(data))
        failed = self.run_solver(1, ["--resume", str(both_bad)])
        self.expect(failed.returncode == 1, f"both corrupt: exit 1, got {failed.returncode}")
        self.expect("no good checkpoint in" in failed.stderr and all(str(f) in failed.stderr for f in files),
                    "both corrupt: the message names each file: " + failed.stderr.strip()[:300])
        self.expect(not (both_bad / "summary.json").exists(), "both corrupt: no result")


if __name__ == "__main__":
    run_tests()
