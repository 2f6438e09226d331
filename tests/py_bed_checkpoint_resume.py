"""Bed preparation checkpoints (issue 28): a bed being prepared (crater-solve --bed-only) writes
bed-checkpoint-<step>.h5 files; interrupted twice, by SIGTERM (it checkpoints, then stops with exit
code 4) mid-settle and by SIGKILL of the whole process tree mid-relax,
and resumed each time with --resume DIR, it saves a bed.h5 whose every dataset (positions,
velocities, forces, contacts and their histories, φ, the settled time, the inserted count) is the
uninterrupted preparation's to the last bit, on 1 rank and on 2 (mpirun). The same for a bed
settled softer and stiffened (bed.settling_stiffness_scale), killed while it stiffens. The
checkpoints are removed once the bed is saved, and a checkpoint resumed with another scene's
--spec is refused, naming both bed hashes.

The scene is tiny's bed settled to a looser calm (settle_energy_ratio 1e-2) from a denser pour,
so that each preparation takes seconds; checkpoints every 0.2 s of wall time. SIGTERM is sent
mid-settle only: a stop is honoured at the next list rebuild, and a bed at rest in its relaxation
may not rebuild before it is done (the 2-rank SIGTERM mid-relax of the first version of this test
then found the bed finished instead: docs/known_gaps.md).

usage: py_bed_checkpoint_resume.py --source-dir REPO --binary-dir BUILD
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

MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
           "OMPI_MCA_rmaps_base_oversubscribe": "1"}
INTERVAL = 0.2  # wall s between checkpoints: a few in each relaxation
RELAXING = ("(relax)", "(trim_relax)")


def bed_datasets(path):
    """Every dataset and attribute of a bed file, as bytes (strings as text)."""
    found = {}

    def visit(name, obj):
        if isinstance(obj, h5py.Dataset):
            value = obj[()]
            if isinstance(value, np.ndarray) and value.dtype == object:
                found[name] = [str(v) for v in value.ravel()]
            else:
                found[name] = np.asarray(value).tobytes()

    with h5py.File(path, "r") as f:
        f.visititems(visit)
        found.update({"@" + k: str(v) for k, v in f.attrs.items()})
    return found


class BedCheckpointResumeTest(CraterTestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.work = pathlib.Path(cls.tmp.name)
        cls.solver = str(pathlib.Path(cls.binary_dir) / "solver" / "crater-solve")
        spec = json.loads((pathlib.Path(cls.source_dir) / "deploy/scenes/tiny.json").read_text())
        spec["numerics"]["checkpoint_interval"] = INTERVAL
        spec["bed"].update({"settle_energy_ratio": 1e-2, "insertion_packing_fraction": 0.45})
        cls.spec = cls.write_spec("quick.json", spec)
        spec["bed"]["settling_stiffness_scale"] = 0.25
        cls.soft_spec = cls.write_spec("soft.json", spec)
        spec["bed"]["seed"] = 8
        cls.other_spec = cls.write_spec("other.json", spec)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    @classmethod
    def write_spec(cls, name, spec):
        path = cls.work / name
        path.write_text(json.dumps(spec))
        return path

    def command(self, ranks, args):
        prefix = ["mpirun", "-n", str(ranks)] if ranks > 1 else []
        return prefix + [self.solver] + args

    def prepare(self, ranks, spec, name):
        """The uninterrupted preparation's bed file."""
        out = self.work / name
        done = subprocess.run(self.command(ranks, ["--spec", str(spec), "--out", str(out), "--bed-only"]),
                              capture_output=True, text=True, timeout=600, env={**os.environ, **MPI_ENV})
        self.assertEqual(done.returncode, 0, done.stdout + done.stderr)
        return out / "bed.h5"

    def interrupted(self, ranks, args, out, log, until, how):
        """Runs crater-solve until its log names a checkpoint of a stage in `until`, then stops it:
        "term" sends SIGTERM to mpirun or the solver (the ranks checkpoint, then stop), "kill"
        SIGKILLs the whole process group. Returns the log's text."""
        with open(log, "w") as sink:
            process = subprocess.Popen(self.command(ranks, args), stdout=sink, stderr=subprocess.STDOUT,
                                       env={**os.environ, **MPI_ENV}, start_new_session=True)
            deadline = time.monotonic() + 300
            while not any(f"{stage}: step" in log.read_text() for stage in until):
                self.assertIsNone(process.poll(), f"ended before a checkpoint of {until}: " + log.read_text()[-2000:])
                self.assertLess(time.monotonic(), deadline)
                time.sleep(0.02)
            if how == "term":
                process.send_signal(signal.SIGTERM)
            else:
                os.killpg(process.pid, signal.SIGKILL)
            process.wait(timeout=300)
        text = log.read_text()
        if how == "term":
            self.expect("stopped by a signal during bed preparation" in text,
                        f"SIGTERM on {ranks} rank(s): the preparation stopped after its checkpoint")
            step = int(text.split("checkpoint at step ")[1].split()[0])
            newest = sorted(out.glob("bed-checkpoint-*.h5"))[-1]
            self.expect(newest.name == f"bed-checkpoint-{step:012d}.h5",
                        f"SIGTERM on {ranks} rank(s): the newest checkpoint {newest.name} is the signal's (step {step})")
        return text

    def expect_resumed_at(self, log_text, stages, what):
        line = next((l for l in log_text.splitlines() if "resumed from step" in l), "")
        self.expect(any(f"of the bed's {s}," in line for s in stages), f"{what}: {line.strip()[:160]}")

    def expect_same_bed(self, reference, out, what):
        ref, new = bed_datasets(reference), bed_datasets(out / "bed.h5")
        differing = sorted(k for k in set(ref) | set(new) if ref.get(k) != new.get(k))
        self.expect(not differing, f"{what}: the bed's {len(ref)} datasets identical (differing: {differing})")
        self.expect(not list(out.glob("bed-checkpoint-*.h5")), f"{what}: the bed checkpoints removed")
        self.expect((out / "bed.json").exists(), f"{what}: the bed described")

    def test_interrupted_twice_is_bit_identical(self):
        for ranks, first, second in ((1, "term", "kill"), (2, "term", "kill")):
            what = f"{ranks} rank(s), {first} mid-settle, {second} mid-relax"
            out = self.work / f"twice-{ranks}"
            self.interrupted(ranks, ["--spec", str(self.spec), "--out", str(out), "--bed-only"], out,
                             self.work / f"twice-{ranks}-a.log", ("(settle)",), first)
            self.expect(not (out / "bed.h5").exists(), f"{what}: interrupted before the bed was saved")
            if ranks == 1:
                self.expect_refused_for_another_scene(out)
            log = self.interrupted(ranks, ["--resume", str(out)], out, self.work / f"twice-{ranks}-b.log",
                                   RELAXING, second)
            self.expect_resumed_at(log, ("settle",), f"{what}: the first resume starts mid-settle")
            done = subprocess.run(self.command(ranks, ["--resume", str(out)]), capture_output=True, text=True,
                                  timeout=600, env={**os.environ, **MPI_ENV})
            self.assertEqual(done.returncode, 0, done.stdout + done.stderr)
            self.expect_resumed_at(done.stdout, ("relax", "trim_relax"), f"{what}: the second resume starts mid-relax")
            self.expect("bed ready" in done.stdout, f"{what}: the resumed run ends at the bed (--bed-only kept)")
            self.expect_same_bed(self.prepare(ranks, self.spec, f"reference-{ranks}"), out, what)

    def expect_refused_for_another_scene(self, out):
        copy = self.work / "other-scene"
        shutil.copytree(out, copy)
        refused = subprocess.run([self.solver, "--resume", str(copy), "--spec", str(self.other_spec)],
                                 capture_output=True, text=True, timeout=120)
        self.expect(refused.returncode == 2, f"another scene's --spec: exit 2, got {refused.returncode}")
        self.expect("is of another scene's bed" in refused.stderr,
                    "another scene's --spec: refused saying so: " + refused.stderr.strip()[:300])
        self.expect(not (copy / "bed.h5").exists(), "another scene's --spec: no bed")

    def test_stiffening_killed_and_resumed(self):
        out = self.work / "soft"
        self.interrupted(1, ["--spec", str(self.soft_spec), "--out", str(out), "--bed-only"], out,
                         self.work / "soft-a.log", ("(stiffen)", "(stiffen_calm)"), "kill")
        done = subprocess.run([self.solver, "--resume", str(out)], capture_output=True, text=True, timeout=600)
        self.assertEqual(done.returncode, 0, done.stdout + done.stderr)
        self.expect_resumed_at(done.stdout, ("stiffen", "stiffen_calm"), "soft bed: resumed while it stiffened")
        self.expect_same_bed(self.prepare(1, self.soft_spec, "reference-soft"), out, "soft bed, killed while stiffening")


if __name__ == "__main__":
    run_tests()
