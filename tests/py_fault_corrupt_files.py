"""Damaged files on disk (issue 32), with a real craterd on real files:
  - jobs.sqlite and studies.sqlite truncated to 0 bytes, cut short, or with garbage in the
    header or inside: craterd refuses to start, naming the file, and leaves it as it was (a
    damaged store is never silently replaced by a new, empty one);
  - a data directory craterd cannot write in: refused at start, naming it;
  - the event log of a finished job cut mid-record, with garbage appended, with a record that
    does not parse, or with an absurd length prefix: GetJob, ListJobs and the dashboard still
    answer, WatchJob sends the events before the damage and ends (OK, or DATA_LOSS naming the
    log), and the daemon keeps serving.
The daemon's solver is a stub that exits at once (every job ends FAILED with its reason): the
files are the daemon's own, written by it."""
import http.client
import json
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.parse

from crater_test_support import CraterTestCase, TOKENS, run_tests, start_daemon, stop_daemon


def start_failure(binary_dir, work, solver, timeout=30):
    """Starts craterd expecting it to refuse: returns (exit code, stderr)."""
    try:
        daemon, _ = start_daemon(binary_dir, work, solver_path=solver)
    except AssertionError as refused:
        return 1, str(refused)
    stop_daemon(daemon)
    return 0, ""


def records(log):
    """The length-delimited records of an event log, each with its length prefix."""
    out, at = [], 0
    while at < len(log):
        size, shift, start = 0, 0, at
        while True:
            byte = log[at]
            at += 1
            size |= (byte & 0x7F) << shift
            shift += 7
            if not byte & 0x80:
                break
        out.append(log[start:at + size])
        at += size
    return out


class CorruptFilesTest(CraterTestCase):
    def setUp(self):
        sys.path.insert(0, str(pathlib.Path(self.source_dir) / "client" / "python"))
        from crater_client import _stubs  # noqa: F401
        self.tmp = pathlib.Path(tempfile.mkdtemp(prefix="crater-corrupt-"))
        self.solver = self.tmp / "stub-solve"
        self.solver.write_text("#!/bin/sh\necho 'crater-solve: stub' >&2\nexit 3\n")
        self.solver.chmod(0o755)
        self.spec = (pathlib.Path(self.source_dir) / "deploy" / "scenes" / "tiny.json").read_text()

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def grpc(self, port):
        import grpc
        from crater.v1 import service_pb2_grpc
        channel = grpc.insecure_channel(f"127.0.0.1:{port}")
        return channel, service_pb2_grpc.ImpactServiceStub(channel), [("authorization", f"Bearer {TOKENS['alice']}")]

    def finished_jobs(self, work, n=3):
        """A data directory with n jobs that ran (and failed) and ended; returns their ids."""
        from crater.v1 import service_pb2, events_pb2
        daemon, port = start_daemon(self.binary_dir, work, solver_path=self.solver)
        try:
            channel, jobs, metadata = self.grpc(port)
            ids = [jobs.SubmitImpact(service_pb2.SubmitImpactRequest(spec_json=self.spec), metadata=metadata,
                                     timeout=30).id for _ in range(n)]
            deadline = time.monotonic() + 60
            while any(jobs.GetJob(service_pb2.GetJobRequest(job_id=i), metadata=metadata, timeout=10).state
                      not in (events_pb2.FAILED, events_pb2.SUCCEEDED) for i in ids):
                self.assertLess(time.monotonic(), deadline, "the stub's jobs end")
                time.sleep(0.1)
            channel.close()
        finally:
            stop_daemon(daemon)
        return ids

    def test_damaged_stores_are_refused_at_start(self):
        pristine = self.tmp / "pristine"
        pristine.mkdir()
        self.finished_jobs(pristine)
        data = pristine / "data"
        for store in ("jobs.sqlite", "studies.sqlite"):
            size = (data / store).stat().st_size
            self.assertGreater(size, 0, f"{store} was written")
            damages = {
                "truncated to 0 bytes": lambda b: b"",
                "cut to 100 bytes": lambda b: b[:100],
                "cut to half": lambda b: b[: max(len(b) // 2, 4096)] if len(b) > 4096 else b[:2048],
                "garbage header": lambda b: os.urandom(100) + b[100:],
                "all garbage": lambda b: os.urandom(len(b)),
                "garbage page": lambda b: b[:4096] + os.urandom(4096) + b[8192:] if len(b) > 4096
                else b[:200] + os.urandom(len(b) - 200),
            }
            for name, damage in damages.items():
                work = self.tmp / f"{store}-{name.replace(' ', '-')}"
                shutil.copytree(pristine, work)
                for suffix in ("-wal", "-shm"):
                    (work / "data" / (store + suffix)).unlink(missing_ok=True)
                damaged = damage((work / "data" / store).read_bytes())
                (work / "data" / store).write_bytes(damaged)
                code, message = start_failure(self.binary_dir, work, self.solver)
                self.expect(code != 0 and store in message,
                            f"{store} {name}: craterd refuses to start naming it: {message.strip()[-300:]!r}")
                self.expect((work / "data" / store).read_bytes() == damaged,
                            f"{store} {name}: the damaged file is left as it was, not replaced")

    def test_unwritable_data_dir_is_refused_at_start(self):
        work = self.tmp / "readonly"
        (work / "data" / "jobs").mkdir(parents=True)
        (work / "data").chmod(0o555)
        (work / "data" / "jobs").chmod(0o555)
        config = work / "craterd.conf"
        config.write_text("\n".join(['listen_address: "127.0.0.1:0"', 'data_dir: "data"',
                                     f'solver_path: "{self.solver}"',
                                     f'users {{ name: "alice" token: "{TOKENS["alice"]}" }}']) + "\n")
        for path in (self.tmp, work):
            path.chmod(0o755)
        command = [str(pathlib.Path(self.binary_dir) / "server" / "craterd"), "--config", str(config)]
        if os.geteuid() == 0:  # root writes anywhere: run it as nobody, as craterd runs unprivileged
            command = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", *command]
        result = subprocess.run(command, capture_output=True, text=True, timeout=30)
        self.expect(result.returncode != 0 and "data_dir" in result.stderr and "write" in result.stderr,
                    f"an unwritable data_dir is refused at start, naming it: {result.stderr.strip()!r}")

    def test_damaged_event_log_of_a_finished_job(self):
        import grpc
        from crater.v1 import service_pb2
        work = self.tmp / "events"
        work.mkdir()
        ids = self.finished_jobs(work, n=6)
        data = work / "data"
        logs = {i: (data / "jobs" / i / "events.log").read_bytes() for i in ids}
        first = records(logs[ids[5]])[0]
        garbled = first[:2] + b"\xff" * (len(first) - 2)  # its length prefix intact, its body not
        damages = {
            ids[5]: ("a garbled record between good ones", first + garbled + logs[ids[5]][len(first):]),
            ids[0]: ("cut mid-record", logs[ids[0]][:-3]),
            ids[1]: ("garbage appended", logs[ids[1]] + os.urandom(64)),
            ids[2]: ("an unparsable record", logs[ids[2]][:5] + b"\x05\xff\xff\xff\xff\xff" + logs[ids[2]][5:]),
            ids[3]: ("an absurd length prefix", b"\xff\xff\xff\xff\x0f" + logs[ids[3]]),
            ids[4]: ("all garbage", os.urandom(len(logs[ids[4]]))),
        }
        for job_id, (_, damaged) in damages.items():
            (data / "jobs" / job_id / "events.log").write_bytes(damaged)
        daemon, port = start_daemon(self.binary_dir, work, ["dashboard { listen_address: \"127.0.0.1:0\" }"],
                                    solver_path=self.solver)
        web_port = int(daemon.stdout.readline().rsplit(" ", 1)[1])
        try:
            channel, jobs, metadata = self.grpc(port)
            listed = jobs.ListJobs(service_pb2.ListJobsRequest(), metadata=metadata, timeout=10)
            self.expect(len(listed.jobs) == 6, "ListJobs answers with every job")
            for job_id, (name, _) in damages.items():
                job = jobs.GetJob(service_pb2.GetJobRequest(job_id=job_id), metadata=metadata, timeout=10)
                self.expect(job.state != 0, f"{name}: GetJob answers ({job.state}, {job.reason!r})")
                events, status = [], "OK"
                try:
                    for response in jobs.WatchJob(service_pb2.WatchJobRequest(job_id=job_id), metadata=metadata,
                                                  timeout=20):
                        if response.HasField("event"):
                            events.append(response.event.seq)
                except grpc.RpcError as e:
                    status = f"{e.code().name}: {e.details()}"
                clear = status == "OK" or (status.startswith("DATA_LOSS") and "events.log" in status)
                self.expect(clear and events == list(range(1, len(events) + 1)),
                            f"{name}: WatchJob sends seq {events} and ends clearly ({status})")
                web = http.client.HTTPConnection("127.0.0.1", web_port, timeout=20)
                web.request("POST", "/api/login", body=urllib.parse.urlencode({"token": TOKENS["alice"]}),
                            headers={"Content-Type": "application/x-www-form-urlencoded"})
                login = web.getresponse()
                login.read()
                cookie = login.getheader("Set-Cookie", "").split(";", 1)[0]
                answers = []
                for path in (f"/api/jobs/{job_id}", f"/api/jobs/{job_id}/events", "/api/jobs"):
                    web.request("GET", path, headers={"Cookie": cookie})
                    response = web.getresponse()
                    answers.append((response.status, response.read().decode("utf-8", "replace")))
                web.close()
                # a damaged log is the server's problem: 500 naming it, or the stream's error event
                clear = all(s < 500 or "events.log" in body for s, body in answers)
                self.expect(clear, f"{name}: the dashboard answers {[(s, b[-120:]) for s, b in answers]}")
            self.assertIsNone(daemon.poll(), "craterd is still running")
            self.expect(jobs.SubmitImpact(service_pb2.SubmitImpactRequest(spec_json=self.spec), metadata=metadata,
                                          timeout=30).id != "", "and still accepts jobs")
            channel.close()
        finally:
            stop_daemon(daemon)

    def test_damaged_prepared_bed(self):
        """A bed in the cache that is not a readable bed (garbage; an HDF5 signature and zeros; a
        cut-off file) and has no description with a checksum: the real crater-solve finds it at
        use and the job fails naming it and saying how to have it prepared again (a bed with a
        checksum that no longer matches is prepared again: test_service_integrity)."""
        from crater.v1 import service_pb2, events_pb2
        spec = json.loads(self.spec)
        spec["stop"]["max_time"] = 0.002
        spec_json = json.dumps(spec)
        admit = subprocess.run([str(pathlib.Path(self.binary_dir) / "tests" / "crater-spec-admit")],
                               input=f"spec {spec_json}\n", capture_output=True, text=True, timeout=60)
        verdict, grains, bed_hash = admit.stdout.split()
        self.assertEqual("accept", verdict, admit.stdout)
        damages = {"garbage": os.urandom(8192), "signature and zeros": b"\x89HDF\r\n\x1a\n" + bytes(8192),
                   "empty": b""}
        for name, damaged in damages.items():
            work = self.tmp / f"bed-{name.replace(' ', '-')}"
            (work / "data" / "beds").mkdir(parents=True)
            (work / "data" / "beds" / f"{bed_hash}.h5").write_bytes(damaged)
            daemon, port = start_daemon(self.binary_dir, work)
            try:
                channel, jobs, metadata = self.grpc(port)
                job = jobs.SubmitImpact(service_pb2.SubmitImpactRequest(spec_json=spec_json), metadata=metadata,
                                        timeout=30)
                deadline = time.monotonic() + 300
                while job.state not in (events_pb2.FAILED, events_pb2.SUCCEEDED, events_pb2.CANCELLED):
                    self.assertLess(time.monotonic(), deadline, f"{name}: the job ends")
                    time.sleep(0.5)
                    job = jobs.GetJob(service_pb2.GetJobRequest(job_id=job.id), metadata=metadata, timeout=10)
                self.expect(job.state == events_pb2.FAILED and bed_hash in job.reason,
                            f"{name}: the job fails at use, naming the bed: {events_pb2.JobState.Name(job.state)} "
                            f"{job.reason[:300]!r}")
                self.expect("Remove it (" in job.reason and "prepares it again" in job.reason,
                            f"{name}: the reason says how to have the bed prepared again: {job.reason[-300:]!r}")
                channel.close()
            finally:
                stop_daemon(daemon)


if __name__ == "__main__":
    run_tests()
