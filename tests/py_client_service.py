"""The Python client against a real craterd on a loopback port with real crater-solve runs:
submit, watch live (numpy arrays, contiguous sequence numbers), resume a watch, wait, result,
fetch and read the HDF5 file with h5py; the right errors for a wrong token, another user's job
and a bad spec; what to do when the server is down or the token missing, "did you mean" for a
misspelt field, and the one version in summary.json and the package (issue 33)."""
import json
import pathlib
import sys
import tempfile
import time

import h5py
import numpy as np

from crater_test_support import CraterTestCase, TOKENS, run_tests, start_daemon, stop_daemon


class ClientServiceTest(CraterTestCase):
    def test_client_service(self):
        sys.path.insert(0, str(pathlib.Path(self.source_dir) / "client" / "python"))
        from crater_client import Client, CraterError

        spec = json.loads((pathlib.Path(self.source_dir) / "deploy" / "scenes" / "tiny.json").read_text())
        spec["stop"]["max_time"] = 0.03  # a short impact keeps the test quick
        with tempfile.TemporaryDirectory() as tmp:
            work = pathlib.Path(tmp)
            daemon, port = start_daemon(self.binary_dir, work)
            try:
                address = f"127.0.0.1:{port}"
                alice = Client(address, TOKENS["alice"])
                job = alice.submit(spec, request_id="py-client-1")
                self.expect(alice.submit(spec, request_id="py-client-1").id == job.id, "a retried submit is the same job")
                events = list(job.watch())
                seqs = [e.seq for e in events]
                self.expect(seqs == list(range(1, len(seqs) + 1)), f"{len(seqs)} events, contiguous from 1")
                kinematics = [e for e in events if e.kind == "kinematics"]
                self.expect(kinematics and kinematics[0].data["velocity"].shape[1] == 3 and
                            kinematics[0].data["time"].shape[0] == kinematics[0].data["velocity"].shape[0],
                            "kinematics batches arrive as numpy arrays")
                temperature = [e for e in events if e.kind == "temperature"]
                self.expect(temperature and temperature[-1].data["theta"].ndim == 2 and
                            temperature[-1].data["theta"].shape == (len(temperature[-1].data["y"]), len(temperature[-1].data["x"])),
                            "temperature slices arrive as 2D arrays with their cell centres")
                self.expect(events[-1].kind == "state" and events[-1].data["state"] == "SUCCEEDED", "the watch ends SUCCEEDED")
                middle = seqs[len(seqs) // 2]
                self.expect([e.seq for e in job.watch(after_seq=middle)] == seqs[middle:],
                            f"a watch resumed after seq {middle} gets exactly the rest")
                self.expect(job.wait().state == "SUCCEEDED", "wait() returns the finished job")
                result = job.result()
                self.expect(result["penetration_depth_m"] > 0 and result["grains"] > 1000,
                            f"result(): delta = {result['penetration_depth_m']:.4g} m, {result['grains']} grains")
                path = job.fetch(work / "fetched.h5")
                with h5py.File(path, "r") as f:
                    delta = float(f["observables/summary/penetration_depth_m"][()])
                    y = f["observables/projectile/position/value"][:, 1]
                self.expect(delta == result["penetration_depth_m"], "the fetched HDF5 file reads back and matches result()")
                self.expect(np.all(np.isfinite(y)), "its projectile trajectory is finite")

                try:
                    Client(address, "not-a-valid-token-at-all").job(job.id)
                    self.expect(False, "a wrong token was accepted")
                except CraterError as e:
                    self.expect(e.code == "UNAUTHENTICATED", f"wrong token: {e}")
                try:
                    Client(address, TOKENS["bob"]).job(job.id).cancel()
                    self.expect(False, "another user's job was reachable")
                except CraterError as e:
                    self.expect(e.code == "PERMISSION_DENIED", f"another user's job: {e}")
                import crater_client
                self.expect(result["engine_version"] == crater_client.__version__,
                            f"summary.json's engine_version is the package's version {crater_client.__version__}")
                try:
                    Client(address, "").job(job.id)
                    self.expect(False, "a call without a token was accepted")
                except CraterError as e:
                    self.expect(e.code == "UNAUTHENTICATED" and "CRATER_TOKEN" in e.details, f"no token says how to set one: {e}")
                try:
                    Client("127.0.0.1:1", TOKENS["alice"]).job(job.id)
                    self.expect(False, "a closed port answered")
                except CraterError as e:
                    self.expect(e.code == "UNAVAILABLE" and "cannot reach craterd at 127.0.0.1:1" in e.details
                                and "is it running?" in e.details and "failed to connect" not in e.details,
                                f"a server that is down: {e}")
                typo = dict(spec, projectile={**spec["projectile"], "drop_heigth": 0.05})
                try:
                    alice.submit(typo)
                    self.expect(False, "a misspelt field was accepted")
                except CraterError as e:
                    self.expect(e.details.startswith("projectile.drop_heigth: unknown field (did you mean drop_height?)"),
                                f"a misspelt field gets a suggestion, without spec_json.: {e.details}")
                bad = dict(spec, projectile=dict(spec["projectile"], diameter=-1))
                try:
                    alice.submit(bad)
                    self.expect(False, "a bad spec was accepted")
                except CraterError as e:
                    self.expect(e.code == "INVALID_ARGUMENT" and e.details.startswith("projectile.diameter"), f"bad spec: {e}")
                # The job store records the solver's exit shortly after its last event: allow 10 s.
                deadline = time.monotonic() + 10
                while not alice.jobs(state="SUCCEEDED") and time.monotonic() < deadline:
                    time.sleep(0.2)
                self.expect([j.id for j in alice.jobs(state="SUCCEEDED")] == [job.id], "jobs() lists the finished job")
                from crater_client.live import watch_and_plot
                live = watch_and_plot(job, work / "live", interval=0.0)
                self.expect(sorted(p.name for p in live) == ["live_kinematics.png", "live_temperature.png"] and
                            all(p.stat().st_size > 10000 for p in live), "the live plots are drawn from the event stream")

                beds = alice.beds()
                self.expect(len(beds) == 1 and int(beds[0]["grains"]) == result["grains"] and beds[0]["bed_hash"] == job.info.bed_hash,
                            f"beds() lists the impact's bed: {beds[0]['bed_hash']}")
            finally:
                stop_daemon(daemon)


if __name__ == "__main__":
    run_tests()
