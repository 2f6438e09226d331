"""craterd as its operator watches it (issue 33): the dashboard port's /metrics (Prometheus' text
format, no login) scraped before, during and after a tiny job, with the counters moving (the
job submitted, then running with a measured particle-steps/s, a watcher open and events relayed
to it, then finished SUCCEEDED; a bad spec and a bad token counted as refusals by code), and the
structured log (JSON lines in <data_dir>/craterd.jsonl) holding the job's and a study's
transitions, the refusal naming its field and the authentication failure, each line one JSON
object with a time and an event."""
import json
import pathlib
import re
import sys
import tempfile
import threading
import time
import urllib.request

from crater_test_support import CraterTestCase, TOKENS, run_tests, start_daemon, stop_daemon


def scrape(port):
    """The /metrics page as {'name{labels}': value}, checking the format on the way."""
    with urllib.request.urlopen(f"http://127.0.0.1:{port}/metrics", timeout=30) as answer:
        assert answer.status == 200
        assert answer.headers["Content-Type"].startswith("text/plain; version=0.0.4")
        text = answer.read().decode()
    values = {}
    for line in text.splitlines():
        if line.startswith("#"):
            assert re.match(r"# (HELP|TYPE) crater_\w+ ", line), line
            continue
        m = re.fullmatch(r'(crater_\w+(?:\{\w+="\w+"\})?) (\S+)', line)
        assert m, f"not a Prometheus sample line: {line!r}"
        values[m.group(1)] = float(m.group(2))
    return values


class ServiceObservabilityTest(CraterTestCase):
    def test_metrics_and_structured_log(self):
        sys.path.insert(0, str(pathlib.Path(self.source_dir) / "client" / "python"))
        from crater_client import Client, CraterError

        spec = json.loads((pathlib.Path(self.source_dir) / "deploy" / "scenes" / "tiny.json").read_text())
        spec["stop"]["max_time"] = 0.02
        with tempfile.TemporaryDirectory() as tmp:
            work = pathlib.Path(tmp)
            daemon, port = start_daemon(self.binary_dir, work, ['dashboard { listen_address: "127.0.0.1:0" }'])
            try:
                web = int(daemon.stdout.readline().rsplit(" ", 1)[1])
                before = scrape(web)
                self.expect(before["crater_jobs_queued"] == before["crater_jobs_running"] == 0
                            and before["crater_jobs_submitted_total"] == 0 and before["crater_watchers"] == 0,
                            f"a fresh daemon: no jobs, no watchers: {before}")
                alice = Client(f"127.0.0.1:{port}", TOKENS["alice"])
                try:
                    alice.submit(dict(spec, projectile={"diameter": 0.015, "drop_heigth": 0.05}))
                except CraterError as e:
                    self.expect(e.code == "INVALID_ARGUMENT", f"a misspelt field is refused: {e}")
                try:
                    Client(f"127.0.0.1:{port}", "not-a-token-of-anyone").jobs()
                except CraterError as e:
                    self.expect(e.code == "UNAUTHENTICATED", f"an unknown token is refused: {e.code}")
                job = alice.submit(spec)
                # A watcher held open while the job runs.
                seen = []
                watcher = threading.Thread(target=lambda: seen.extend(job.watch()), daemon=True)
                watcher.start()
                during, deadline = None, time.monotonic() + 900
                while time.monotonic() < deadline:
                    m = scrape(web)
                    if m["crater_jobs_running"] == 1 and m["crater_particle_steps_per_second"] > 0:
                        during = m
                        break
                    time.sleep(0.5)
                self.assertIsNotNone(during, "the job ran with a measured rate within 15 minutes")
                self.expect(during["crater_jobs_submitted_total"] == 1 and during["crater_watchers"] >= 1
                            and during["crater_events_relayed_total"] > 0,
                            f"while it runs: submitted 1, a watcher open, events relayed, "
                            f"{during['crater_particle_steps_per_second']:.3g} particle-steps/s")
                watcher.join(timeout=900)
                self.expect(job.refresh().state == "SUCCEEDED", "the job SUCCEEDED")
                study = alice.submit_study(spec, axes=[{"path": "projectile.drop_height", "values": [0.03]}],
                                           name="one member")
                self.expect(study.wait(timeout=900).state == "SUCCEEDED", "a one-member study SUCCEEDED")
                time.sleep(0.3)  # the watcher's stream has closed
                after = scrape(web)
                self.expect(after["crater_jobs_finished_total{state=\"SUCCEEDED\"}"] == 2
                            and after["crater_jobs_running"] == 0 and after["crater_jobs_queued"] == 0,
                            f"after: two jobs finished SUCCEEDED, none left: {after}")
                self.expect(after["crater_events_relayed_total"] >= len(seen) > 0
                            and after["crater_events_relayed_total"] > during["crater_events_relayed_total"],
                            f"every event the watcher saw ({len(seen)}) was counted as relayed: "
                            f"{after['crater_events_relayed_total']:.0f}")
                self.expect(after["crater_watchers"] == 0, "the watcher's stream closed: 0 watchers")
                self.expect(after.get('crater_refusals_total{code="INVALID_ARGUMENT"}', 0) >= 1
                            and after.get('crater_refusals_total{code="UNAUTHENTICATED"}', 0) == 1,
                            f"the refusals by code: { {k: v for k, v in after.items() if 'refusals' in k} }")
            finally:
                stop_daemon(daemon)
            lines = (work / "data" / "craterd.jsonl").read_text().splitlines()
            records = [json.loads(line) for line in lines]
            self.expect(all(re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z", r["time"]) and r["event"] for r in records),
                        f"{len(records)} lines, each a JSON object with a UTC time and an event")
            steps = [(r["from"], r["to"]) for r in records if r["event"] == "job" and r["job"] == job.id]
            self.expect(steps == [("", "QUEUED"), ("QUEUED", "RUNNING"), ("RUNNING", "SUCCEEDED")],
                        f"the job's transitions: {steps}")
            studies = [(r["from"], r["to"]) for r in records if r["event"] == "study" and r["study"] == study.id]
            self.expect(studies[0] == ("", "QUEUED") and studies[-1][1] == "SUCCEEDED",
                        f"the study's transitions: {studies}")
            refusals = [r for r in records if r["event"] == "refusal" and r["code"] == "INVALID_ARGUMENT"]
            self.expect(any("drop_heigth" in r["message"] and r["method"].endswith("/SubmitImpact") for r in refusals),
                        f"the refusal names the field: {[r['message'][:80] for r in refusals]}")
            auth = [r for r in records if r["event"] == "auth_failure"]
            self.expect(len(auth) == 1 and auth[0]["method"].endswith("/ListJobs") and "not-a-token" not in json.dumps(auth),
                        f"one auth failure, without the token: {auth}")


if __name__ == "__main__":
    run_tests()
