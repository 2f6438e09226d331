"""A study carried to a new machine (deploy/validation/run_studies.py): a 2-member study on tiny
runs to the end through a real craterd and is archived; a second craterd with an empty store (the
new machine) is then given the same study file and the archive, in which member 1 is marked
unfinished. Member 0 must not run again (its new job cancelled, its archived row and job id kept,
no result fetched for it), member 1 must run on the new daemon, and the archive then holds both
as SUCCEEDED with their results."""
import json
import os
import pathlib
import subprocess
import sys
import tempfile

import pandas as pd

from crater_test_support import CraterTestCase, TOKENS, run_tests, start_daemon, stop_daemon


class StudyCarryOverTest(CraterTestCase):
    def run_studies(self, port, study, collect, archive):
        root = pathlib.Path(self.source_dir)
        env = dict(os.environ, PYTHONPATH=str(root / "client" / "python"))
        run = subprocess.run(["/usr/bin/python3", str(root / "deploy" / "validation" / "run_studies.py"),
                              "--server", f"127.0.0.1:{port}", "--token", TOKENS["alice"], "--collect",
                              str(collect), "--archive", str(archive), str(study)],
                             capture_output=True, text=True, env=env, timeout=900)
        self.assertEqual(run.returncode, 0, run.stdout + run.stderr)
        return run.stdout

    def test_finished_members_are_not_run_again(self):
        sys.path.insert(0, str(pathlib.Path(self.source_dir) / "client" / "python"))
        from crater_client import Client
        base = json.loads((pathlib.Path(self.source_dir) / "deploy" / "scenes" / "tiny.json").read_text())
        base["stop"]["max_time"] = 0.02
        with tempfile.TemporaryDirectory() as tmp:
            tmp = pathlib.Path(tmp)
            study = tmp / "carry.json"
            study.write_text(json.dumps({"name": "carry over", "base": base,
                                         "axes": [{"path": "projectile.drop_height", "values": [0.02, 0.05]}]}))
            archive = tmp / "archive"
            runs_csv = archive / "carry_runs.csv"
            (tmp / "first").mkdir()
            daemon, port = start_daemon(self.binary_dir, tmp / "first")
            try:
                self.run_studies(port, study, tmp / "first" / "collected", archive)
            finally:
                stop_daemon(daemon)
            first = pd.read_csv(runs_csv)
            self.assertEqual(list(first["state"]), ["SUCCEEDED", "SUCCEEDED"])
            # The new machine: the archive as committed, but member 1 had not finished there.
            unfinished = first.copy()
            unfinished.loc[1, "state"] = "RUNNING"
            unfinished.to_csv(runs_csv, index=False)
            (archive / "results" / f"{first.loc[1, 'job_id']}.h5").unlink()
            (tmp / "second").mkdir()
            daemon, port = start_daemon(self.binary_dir, tmp / "second")
            try:
                out = self.run_studies(port, study, tmp / "second" / "collected", archive)
                with Client(f"127.0.0.1:{port}", token=TOKENS["alice"]) as client:
                    jobs = {j.id: j.state for j in client.jobs()}
            finally:
                stop_daemon(daemon)
            second = pd.read_csv(runs_csv)
            self.expect("carry: 1 members carried over from the archive" in out, f"one member carried over:\n{out}")
            self.expect(second.loc[0, "job_id"] == first.loc[0, "job_id"], "member 0 keeps its archived job id")
            self.expect(list(second["state"]) == ["SUCCEEDED", "SUCCEEDED"], f"both members SUCCEEDED:\n{second}")
            self.expect(second.loc[0, "penetration_depth_m"] == first.loc[0, "penetration_depth_m"],
                        "member 0's numbers are the archive's")
            self.expect(second.loc[1, "job_id"] in jobs and jobs[second.loc[1, "job_id"]] == "SUCCEEDED",
                        "member 1 ran on the new daemon")
            self.expect(sorted(jobs.values()) == ["CANCELLED", "SUCCEEDED"],
                        f"the new daemon's job for member 0 was cancelled, not run: {jobs}")
            self.expect(not (tmp / "second" / "collected" / "results" / f"{first.loc[0, 'job_id']}.h5").exists(),
                        "no result fetched for the carried member")
            self.expect((archive / "results" / f"{second.loc[1, 'job_id']}.h5").exists(),
                        "member 1's result archived")


class SameMemberTest(CraterTestCase):
    """An archived row is carried only onto the member it describes: an edited study file
    renumbers its members, so the number alone does not tell."""

    def test_identity_columns(self):
        sys.path.insert(0, str(pathlib.Path(self.source_dir) / "deploy" / "validation"))
        sys.path.insert(0, str(pathlib.Path(self.source_dir) / "client" / "python"))
        import run_studies
        live = pd.Series({"member": 3, "point": 1, "replica": 1, "job_id": "a1", "state": "QUEUED",
                          "trim": "whole_grains", "projectile.drop_height": 0.1, "seed": 2,
                          "impact_x_m": 0.006, "impact_z_m": 0.0, "penetration_depth_m": float("nan")})
        archived = live.copy()
        archived[["job_id", "state", "penetration_depth_m"]] = ["0123", "SUCCEEDED", 0.0112]
        self.assertTrue(run_studies.same_member(live, archived))
        for column, other in (("seed", 3), ("trim", "centres"), ("projectile.drop_height", 1.0),
                              ("impact_x_m", 0.0), ("point", 2)):
            changed = archived.copy()
            changed[column] = other
            self.assertFalse(run_studies.same_member(live, changed), column)

    def test_a_job_id_of_digits_stays_text(self):
        sys.path.insert(0, str(pathlib.Path(self.source_dir) / "deploy" / "validation"))
        sys.path.insert(0, str(pathlib.Path(self.source_dir) / "client" / "python"))
        import run_studies
        with tempfile.TemporaryDirectory() as tmp:
            archive = pathlib.Path(tmp)
            (archive / "results").mkdir()
            (archive / "results" / "0123456789012345.h5").write_bytes(b"")
            pd.DataFrame({"member": [0], "job_id": ["0123456789012345"], "state": ["SUCCEEDED"]}).to_csv(
                archive / "s_runs.csv", index=False)
            carried = run_studies.carried_over(archive, "s")
            self.assertEqual(carried[0]["job_id"], "0123456789012345")


if __name__ == "__main__":
    run_tests()
