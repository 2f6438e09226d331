"""Studies from the clients against a real craterd on loopback: the Python client submits a study
of 2 drop heights x 2 impact points on tiny (4 members, one bed; a retry with the same request id
returns the same study), the CLI follows it live to the end and prints its table as CSV, and
pandas' own statistics of the per-run table equal the aggregated rows of study.summary() and of
`crater study table --csv --points`; study.plot() draws means with error bars; the study's HDF5
file (study.fetch, crater study fetch) holds the table and each member's projectile series. Bad
studies are refused naming the field, from both clients."""
import csv
import io
import json
import os
import pathlib
import subprocess
import sys
import tempfile

from crater_test_support import CraterTestCase, TOKENS, run_tests, start_daemon, stop_daemon

AXES = [{"path": "projectile.drop_height", "values": [0.02, 0.05]}]
REPLICAS = {"impact_points": [{"x": 0.0, "z": 0.0}, {"x": 0.004, "z": 0.0}]}


class StudyClientsTest(CraterTestCase):
    def check_close(self, a, b, message):
        self.expect(abs(a - b) <= 1e-12 * max(abs(a), abs(b), 1e-300), f"{message}: {a!r} vs {b!r}")

    def python_side(self, client, base, tmp):
        """Submits the study; returns it once the CLI has watched it to the end (see test_study_clients)."""
        from crater_client import CraterError
        try:
            client.submit_study(base, axes=[{"path": "projectile.drop_height", "values": []}])
            self.expect(False, "an empty axis is refused")
        except CraterError as e:
            self.expect(e.code == "INVALID_ARGUMENT" and e.details.startswith("study.axes[0]: is empty"), f"refused: {e.details}")
        study = client.submit_study(base, axes=AXES, replicas=REPLICAS, name="h on tiny", request_id="clients-1")
        again = client.submit_study(base, axes=AXES, replicas=REPLICAS, name="h on tiny", request_id="clients-1")
        self.expect(again.id == study.id, "a retry with the same request_id returns the same study")
        self.expect(study.info.members_total == 4 and len(study.info.bed_hashes) == 1, "4 members on one bed")
        return study

    def check_tables(self, study, points_csv, tmp):
        runs = study.table()
        self.expect(runs.shape[0] == 4 and set(runs["state"]) == {"SUCCEEDED"}, f"table(): 4 SUCCEEDED runs\n{runs}")
        self.expect(sorted(runs["projectile.drop_height"]) == [0.02, 0.02, 0.05, 0.05], "the axis column holds the values")
        points = study.summary()
        self.expect(points.shape[0] == 2 and list(points["n"]) == [2, 2], "summary(): 2 points of n = 2")
        by_height = runs.groupby("projectile.drop_height")["penetration_depth_m"]
        mean, sd = by_height.mean(), by_height.std(ddof=1)
        for _, p in points.iterrows():
            h = p["projectile.drop_height"]
            self.check_close(p["penetration_depth_m_mean"], mean[h], f"mean delta at h = {h} equals pandas'")
            self.check_close(p["penetration_depth_m_se"], sd[h] / 2 ** 0.5, f"se of delta at h = {h} equals sd/sqrt(n)")
        rows = list(csv.DictReader(io.StringIO(points_csv)))
        self.expect(len(rows) == 2, "the CLI's --points CSV has 2 rows")
        for row in rows:
            h = json.loads(row["projectile.drop_height"])
            self.check_close(float(row["penetration_depth_m_mean"]), mean[h], f"CLI mean delta at h = {h}")
        import matplotlib.figure
        fig = study.plot(x="projectile.drop_height", y="penetration_depth_m")
        self.expect(isinstance(fig, matplotlib.figure.Figure), "plot() returns the Figure, as the plots module does")
        png = pathlib.Path(tmp) / "delta.png"
        fig.savefig(png)
        import matplotlib.image
        pixels = matplotlib.image.imread(png)
        self.expect(pixels[..., :3].std() > 0.05 and len(fig.axes[0].lines) >= 1, "plot() draws the means with error bars")

    def check_download(self, client, study, runs_csv, crater, tmp):
        """DownloadStudy: one HDF5 file with the table and every member's projectile series."""
        import h5py
        import numpy as np
        path = study.fetch(pathlib.Path(tmp) / "study.h5")
        cli_path = pathlib.Path(tmp) / "cli-study.h5"
        run = crater("fetch", study.id, "-o", str(cli_path))
        self.expect(run.returncode == 0 and cli_path.read_bytes() == path.read_bytes(), "CLI fetch gets the same file")
        runs = list(csv.DictReader(io.StringIO(runs_csv)))
        with h5py.File(path, "r") as f:
            depth = f["runs/penetration_depth_m"][:]
            self.expect(np.array_equal(depth, [float(r["penetration_depth_m"]) for r in runs]), "/runs holds the table's runs")
            means = f["points/penetration_depth_m/mean"][:]
            self.expect(np.array_equal(means, study.summary()["penetration_depth_m_mean"].to_numpy()), "/points holds the means")
            self.expect(sorted(f["members"].keys(), key=int) == ["0", "1", "2", "3"], "/members has every member")
            job = client.job(runs[3]["job_id"])
            result = job.fetch(pathlib.Path(tmp) / "member3.h5")
            with h5py.File(result, "r") as r:
                mine = f["members/3/projectile/position/value"][:]
                self.expect(np.array_equal(mine, r["observables/projectile/position/value"][:]) and mine.shape[0] > 10,
                            f"member 3's position series ({mine.shape[0]} samples) equals its own result's")

    def check_base_by_path(self, crater, base, tmp):
        """A study file's base may be a scene file's path (relative to the study file), as
        Python's submit_study takes one (issue 33): the CLI reads the scene and sends it."""
        scenes = pathlib.Path(tmp) / "scenes"
        scenes.mkdir()
        typo = json.loads(json.dumps(base))
        typo["projectile"]["drop_heigth"] = typo["projectile"].pop("drop_height")
        (scenes / "typo.json").write_text(json.dumps(typo))
        study = pathlib.Path(tmp) / "by_path.json"
        study.write_text(json.dumps({"base": "scenes/typo.json", "axes": [{"path": "bed.seed", "values": [1]}]}))
        run = crater("submit", str(study))
        self.expect(run.returncode == 3 and "drop_heigth" in run.stderr and "drop_height" in run.stderr,
                    f"the base scene was read from its path and sent (its typo refused): {run.stderr.strip()}")
        study.write_text(json.dumps({"base": "scenes/missing.json", "axes": []}))
        run = crater("submit", str(study))
        self.expect(run.returncode == 3 and "cannot read" in run.stderr and "missing.json" in run.stderr,
                    f"a base path that does not exist is named: {run.stderr.strip()}")

    def check_single_run(self, client, base, crater):
        """A point of one run has no spread: sd and se are NaN (no zero error bar), in Python and
        in the CLI's CSV."""
        import math
        single = client.submit_study(base, axes=[{"path": "projectile.drop_height", "values": [0.02]}], name="one")
        single.wait(timeout=600)
        points = single.summary()
        self.expect(list(points["n"]) == [1] and math.isnan(points["penetration_depth_m_sd"][0])
                    and math.isnan(points["penetration_depth_m_se"][0]) and points["penetration_depth_m_mean"][0] > 0,
                    f"n = 1: sd and se are NaN, the mean a number\n{points.filter(like='penetration')}")
        rows = list(csv.DictReader(io.StringIO(crater("table", single.id, "--csv", "--points").stdout)))
        self.expect(rows and rows[0]["penetration_depth_m_sd"] == "nan", "the CLI's CSV says nan too")

    def test_study_clients(self):
        sys.path.insert(0, str(pathlib.Path(self.source_dir) / "client" / "python"))
        from crater_client import Client
        cli = str(pathlib.Path(self.binary_dir) / "client" / "crater")
        base = json.loads((pathlib.Path(self.source_dir) / "deploy" / "scenes" / "tiny.json").read_text())
        base["stop"]["max_time"] = 0.02
        with tempfile.TemporaryDirectory() as tmp:
            daemon, port = start_daemon(self.binary_dir, tmp)
            env = dict(os.environ, CRATER_SERVER=f"127.0.0.1:{port}", CRATER_TOKEN=TOKENS["alice"])

            def crater(*words):
                return subprocess.run([cli, "study", *words], capture_output=True, text=True, env=env, timeout=900)

            try:
                bad = pathlib.Path(tmp) / "bad.json"
                bad.write_text(json.dumps({"base": base, "axes": [{"path": "projectile.drop_heigth", "values": [0.1]}]}))
                run = crater("submit", str(bad))
                self.expect(run.returncode == 3 and "study.axes[0].path" in run.stderr and "drop_heigth" in run.stderr,
                            f"CLI: an unknown path is refused with exit 3: {run.stderr.strip()}")
                self.check_base_by_path(crater, base, tmp)
                with Client(f"127.0.0.1:{port}", token=TOKENS["alice"]) as client:
                    study = self.python_side(client, base, tmp)
                    run = crater("watch", study.id)
                    self.expect(run.returncode == 0 and "study SUCCEEDED" in run.stdout, f"CLI watch to the end:\n{run.stdout[-1500:]}")
                    self.expect(run.stdout.count("row: member") == 4, "the live view shows each run's row as it lands")
                    events = list(study.watch())
                    self.expect([e.seq for e in events] == list(range(1, len(events) + 1)), "Python watch: seqs 1..N")
                    members = [e.data for e in events if e.kind == "member"]
                    self.expect(members and all({"index", "point", "replica"} <= set(m) for m in members)
                                and any(m["index"] == 0 and m["point"] == 0 for m in members),
                                "every member event carries index, point and replica, member 0's zeros too")
                    self.expect(sum(e.kind == "row" for e in events) == 4, "Python watch: 4 rows")
                    listed = crater("list")
                    self.expect(listed.returncode == 0 and study.id in listed.stdout and "SUCCEEDED" in listed.stdout,
                                "CLI list shows the study")
                    got = crater("get", study.id)
                    self.expect(got.stdout.count("  member ") == 4, "CLI get lists the 4 members")
                    as_json = crater("get", study.id, "--json")
                    parsed = json.loads(as_json.stdout)
                    self.expect(as_json.returncode == 0 and parsed["id"] == study.id and parsed["state"] == "SUCCEEDED"
                                and [m["index"] for m in parsed["members"]] == [0, 1, 2, 3],
                                "CLI study get --json parses, every member with its index")
                    runs_csv = crater("table", study.id, "--csv")
                    rows = list(csv.DictReader(io.StringIO(runs_csv.stdout)))
                    self.expect(len(rows) == 4 and "penetration_depth_m" in rows[0], "CLI table --csv: 4 runs")
                    points = crater("table", study.id, "--csv", "--points")
                    self.check_tables(study, points.stdout, tmp)
                    self.expect(len(client.studies()) == 1, "client.studies() lists it")
                    self.check_download(client, study, runs_csv.stdout, crater, tmp)
                    self.check_single_run(client, base, crater)
            finally:
                stop_daemon(daemon)


if __name__ == "__main__":
    run_tests()
