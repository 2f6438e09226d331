"""The crater CLI against a real craterd on loopback: submit --watch to the end, list, get,
fetch (read back with h5py, SHA-256 checked, resumed after a broken download), plot into a path
with a quote (no shell), and the exit codes scripts rely on for a bad spec, a wrong token
and a missing job; --json output parsed, unknown options refused, and what to do when the
server is down, the token missing or a field misspelt (issue 33)."""
import hashlib
import json
import os
import pathlib
import re
import subprocess
import tempfile

import h5py

from crater_test_support import CraterTestCase, TOKENS, run_tests, start_daemon, stop_daemon


class CliServiceTest(CraterTestCase):
    def test_cli_service(self):
        cli = str(pathlib.Path(self.binary_dir) / "client" / "crater")
        spec = json.loads((pathlib.Path(self.source_dir) / "deploy" / "scenes" / "tiny.json").read_text())
        spec["stop"]["max_time"] = 0.03
        with tempfile.TemporaryDirectory() as tmp:
            work = pathlib.Path(tmp)
            spec_path = work / "short.json"
            spec_path.write_text(json.dumps(spec))
            daemon, port = start_daemon(self.binary_dir, work)
            env = dict(os.environ, CRATER_SERVER=f"127.0.0.1:{port}", CRATER_TOKEN=TOKENS["alice"])

            def crater(*words, token=None):
                e = dict(env, CRATER_TOKEN=token) if token else env
                return subprocess.run([cli, *words], capture_output=True, text=True, env=e, timeout=300)

            try:
                run = crater("submit", str(spec_path), "--watch")
                self.expect(run.returncode == 0, f"submit --watch exits 0 (got {run.returncode}: {run.stderr})")
                self.expect("SUCCEEDED" in run.stdout and "delta =" in run.stdout,
                            "the live view ends with SUCCEEDED and the summary")
                self.expect("a_y/g" in run.stdout and "ETA" in run.stdout and "depth" in run.stdout,
                            "the live view shows progress, ETA, depth and a_y/g")
                self.expect("ETA    -1 s" not in run.stdout and not re.search(r" 0 steps/s", run.stdout),
                            "the live view prints no ETA -1 s or 0 steps/s before the first measurement")
                job_id = run.stdout.split()[0]
                listed = crater("list")
                self.expect(listed.returncode == 0 and job_id in listed.stdout, "list shows the job")
                got = crater("get", job_id)
                self.expect(got.returncode == 0 and "delta =" in got.stdout, f"get prints the summary: {got.stdout.strip()}")
                as_json = json.loads(crater("list", "--json").stdout)
                self.expect([j["id"] for j in as_json["jobs"]] == [job_id] and as_json["jobs"][0]["state"] == "SUCCEEDED",
                            "list --json parses: the job, SUCCEEDED")
                finished = json.loads(crater("list", "--json", "--state", "QUEUED").stdout)
                self.expect(finished == {"jobs": []}, "list --json --state QUEUED: no jobs, still JSON")
                got_json = json.loads(crater("get", job_id, "--json").stdout)
                self.expect(got_json["job"]["id"] == job_id and got_json["summary"]["penetration_depth_m"] > 0
                            and got_json["summary"]["engine_version"] and "grains" in got_json["summary"],
                            "get --json parses: the job and its summary in metres, defaults included")
                out = work / "fetched.h5"
                fetched = crater("fetch", job_id, "-o", str(out))
                self.expect(fetched.returncode == 0 and out.exists(), "fetch writes the file")
                with h5py.File(out, "r") as f:
                    self.expect("observables/projectile/position/value" in f, "the fetched file is an H5MD result")
                whole = out.read_bytes()
                self.expect(f"sha256 {hashlib.sha256(whole).hexdigest()}" in fetched.stdout, "fetch reports the checked SHA-256")
                resumed = work / "resumed.h5"
                (work / "resumed.h5.part").write_bytes(whole[:1000])  # what a broken download leaves
                again = crater("fetch", job_id, "-o", str(resumed))
                self.expect(again.returncode == 0 and "resumed after 1000" in again.stdout and resumed.read_bytes() == whole,
                            f"fetch resumes a broken download: {again.stdout.strip()}")
                corrupt = work / "corrupt.h5"
                (work / "corrupt.h5.part").write_bytes(b"x" * 1000)
                bad_fetch = crater("fetch", job_id, "-o", str(corrupt))
                self.expect(bad_fetch.returncode == 1 and "SHA-256 mismatch" in bad_fetch.stderr and not corrupt.exists()
                            and not (work / "corrupt.h5.part").exists(), f"a corrupt download is refused: {bad_fetch.stderr.strip()}")

                plots = crater("plot", job_id, "-o", str(work / "plot's dir"))
                self.expect(plots.returncode == 0 and all((work / "plot's dir" / n).stat().st_size > 10000
                                                          for n in ("kinematics.png", "temperature.png", "crater.png")),
                            f"plot fetches the result and writes the plots, into a path with a quote: {plots.stderr}")
                config = work / "client.json"
                config.write_text(json.dumps({"server": f"127.0.0.1:{port}", "token": TOKENS["alice"]}))
                bare = {k: v for k, v in env.items() if k not in ("CRATER_SERVER", "CRATER_TOKEN")}
                from_file = subprocess.run([cli, "--config", str(config), "list"], capture_output=True, text=True,
                                           env=bare, timeout=60)
                self.expect(from_file.returncode == 0 and job_id in from_file.stdout, "server and token from a config file")

                beds = crater("beds")
                self.expect(beds.returncode == 0 and re.search(r"^[0-9a-f]{16} +[0-9]+ grains", beds.stdout, re.M),
                            f"beds lists the bed the impact prepared: {beds.stdout.strip()}")
                again = crater("prepare-bed", str(spec_path), "--watch")
                self.expect(again.returncode == 0 and "SUCCEEDED" in again.stdout, "prepare-bed --watch on a cached bed succeeds")

                bad = dict(spec, coefficients=dict(spec["coefficients"], grain_grain=dict(spec["coefficients"]["grain_grain"], restitution=1.5)))
                bad_path = work / "bad.json"
                bad_path.write_text(json.dumps(bad))
                refused = crater("submit", str(bad_path))
                self.expect(refused.returncode == 3 and "restitution" in refused.stderr,
                            f"a bad spec exits 3 naming the field: {refused.stderr.strip()}")
                wrong = crater("list", token="not-a-valid-token-at-all")
                self.expect(wrong.returncode == 4, f"a wrong token exits 4: {wrong.stderr.strip()}")
                missing = crater("get", "0123456789abcdef")
                self.expect(missing.returncode == 5, f"a missing job exits 5: {missing.stderr.strip()}")
                usage = crater("frobnicate")
                self.expect(usage.returncode == 2, "an unknown command exits 2")
                ignored = crater("list", "--jsonn")
                self.expect(ignored.returncode == 2 and "--jsonn" in ignored.stderr, "an unknown option is not ignored")
                tokenless = subprocess.run([cli, "list"], capture_output=True, text=True, timeout=60,
                                           env=dict(bare, CRATER_SERVER=f"127.0.0.1:{port}", HOME=str(work)))
                self.expect(tokenless.returncode == 4 and "no token given" in tokenless.stderr and "CRATER_TOKEN" in tokenless.stderr,
                            f"no token: exit 4 saying how to set one: {tokenless.stderr.strip()}")
                typo = dict(spec, projectile={**spec["projectile"], "drop_heigth": 0.05})
                typo_path = work / "typo.json"
                typo_path.write_text(json.dumps(typo))
                refused = crater("submit", str(typo_path))
                self.expect(refused.returncode == 3 and "crater: projectile.drop_heigth: unknown field (did you mean drop_height?)"
                            in refused.stderr, f"a misspelt field: {refused.stderr.strip()}")
            finally:
                stop_daemon(daemon)
            down = crater("list")
            self.expect(down.returncode == 7 and f"cannot reach craterd at 127.0.0.1:{port}" in down.stderr
                        and "is it running?" in down.stderr and "failed to connect" not in down.stderr,
                        f"the server down: exit 7 and what to do: {down.stderr.strip()}")


if __name__ == "__main__":
    run_tests()
