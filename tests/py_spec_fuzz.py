"""Fuzzing the spec admission (issue 32) with the descriptor-driven generator of spec_fuzz.py:
  - 10^4 SceneSpec and 10^3 StudyDefinition cases through the daemon's own admission code
    (crater-spec-admit: craterd::AdmitSpec and AdmitStudy as a stdin filter), each verdict
    within a timeout, every refusal naming a field and every acceptance admissible
    (spec_fuzz.judge_refusal, judge_acceptance); the filter must not crash;
  - 10^3 of them through a real craterd's gRPC SubmitImpact (strings that are not UTF-8 sent as
    raw bytes), 10^2 studies through SubmitStudy, and 10^3 hostile requests on the dashboard's
    HTTP API (fuzzed ids, files, tokens, Last-Event-ID, origins, methods), with the daemon's
    RSS and thread count read from /proc before and after. The daemon's solver is a stub that
    exits at once: what is fuzzed is the service, not the physics of the accepted scenes.
Seeded (CRATER_FUZZ_SEED, default 32) and bounded; CRATER_FUZZ_CASES and
CRATER_FUZZ_SERVICE_CASES scale a longer run by hand."""
import collections
import http.client
import json
import os
import pathlib
import selectors
import socket
import subprocess
import sys
import tempfile
import threading
import time
import urllib.parse

from crater_test_support import CraterTestCase, run_tests, start_daemon, stop_daemon

SEED = int(os.environ.get("CRATER_FUZZ_SEED", "32"))
CASES = int(os.environ.get("CRATER_FUZZ_CASES", "10000"))
SERVICE_CASES = int(os.environ.get("CRATER_FUZZ_SERVICE_CASES", "1000"))
CASE_TIMEOUT = 10.0  # seconds for one verdict
FUZZ_TOKEN = "fuzz-token-0123456789abcdef"


def encoded(text):
    """UTF-8, lone surrogates kept as the invalid bytes they stand for."""
    return text.encode("utf-8", "surrogatepass")


def proc_status(pid):
    fields = dict(line.split(":", 1) for line in pathlib.Path(f"/proc/{pid}/status").read_text().splitlines())
    return int(fields["VmRSS"].split()[0]), int(fields["Threads"])


class Tally:
    """Verdicts by category, and the problems (at most the first 20 kept in full)."""

    def __init__(self):
        self.verdicts = collections.Counter()
        self.problems = []

    def problem(self, case, what):
        self.problems.append(f"[{case.kind} {case.category} {case.field}] {what}: {case.text[:200]!r}")

    def report(self, surface):
        print(f"== {surface}: {sum(self.verdicts.values())} cases, {len(self.problems)} problems")
        for key, n in sorted(self.verdicts.items()):
            print(f"   {key}: {n}")
        for line in self.problems[:20]:
            print("   PROBLEM", line)


def judge(tally, case, verdict, scene_pb2, spec_fuzz):
    kind, _, rest = verdict.partition(" ")
    if kind == "accept":
        tally.verdicts[f"{case.kind} accepted"] += 1
        if problem := spec_fuzz.judge_acceptance(case, scene_pb2):
            tally.problem(case, problem)
    elif kind == "refuse":
        code, _, message = rest.partition(" ")
        category, problem = spec_fuzz.judge_refusal(case, int(code), message, scene_pb2.SceneSpec.DESCRIPTOR)
        tally.verdicts[f"{case.kind} refused: {category}"] += 1
        if problem:
            tally.problem(case, f"{problem} ({message[:160]})")
    else:
        tally.verdicts[f"{case.kind} error"] += 1
        tally.problem(case, f"not a verdict: {verdict[:200]}")


class SpecFuzzTest(CraterTestCase):
    def setUp(self):
        sys.path.insert(0, str(pathlib.Path(self.source_dir) / "client" / "python"))
        sys.path.insert(0, str(pathlib.Path(__file__).parent))
        from crater_client import _stubs  # noqa: F401  (puts the generated modules on the path)
        from crater.v1 import scene_pb2
        import spec_fuzz
        self.scene_pb2, self.spec_fuzz = scene_pb2, spec_fuzz
        self.generator = spec_fuzz.SpecGenerator(scene_pb2, self.source_dir, SEED)

    def test_admission_path(self):
        cases = [self.generator.spec_case() for _ in range(CASES)]
        cases += [self.generator.study_case() for _ in range(max(CASES // 10, 1))]
        tool = pathlib.Path(self.binary_dir) / "tests" / "crater-spec-admit"
        started = time.monotonic()
        admit = subprocess.Popen([str(tool)], stdin=subprocess.PIPE, stdout=subprocess.PIPE)

        def feed():
            for case in cases:
                admit.stdin.write(case.kind.encode() + b" " + encoded(case.text) + b"\n")
            admit.stdin.close()

        writer = threading.Thread(target=feed, daemon=True)
        writer.start()
        tally, selector, buffer = Tally(), selectors.DefaultSelector(), b""
        selector.register(admit.stdout, selectors.EVENT_READ)
        for case in cases:
            while b"\n" not in buffer:
                if not selector.select(timeout=CASE_TIMEOUT):
                    admit.kill()
                    self.fail(f"no verdict within {CASE_TIMEOUT} s (a hang) for {case.text[:300]!r}")
                chunk = os.read(admit.stdout.fileno(), 1 << 16)
                if not chunk:
                    admit.wait()
                    self.fail(f"crater-spec-admit ended (exit {admit.returncode}) at {case.text[:300]!r}")
                buffer += chunk
            line, buffer = buffer.split(b"\n", 1)
            judge(tally, case, line.decode("utf-8", "replace"), self.scene_pb2, self.spec_fuzz)
        writer.join()
        self.assertEqual(admit.wait(timeout=30), 0, "crater-spec-admit exits cleanly")
        tally.report(f"admission path, seed {SEED}, {time.monotonic() - started:.1f} s")
        self.assertEqual([], tally.problems[:20])
        self.assertGreater(tally.verdicts["spec accepted"], CASES // 20, "some cases are admissible")

    def test_service_surfaces(self):
        import grpc
        from crater.v1 import service_pb2, service_pb2_grpc, study_pb2, study_pb2_grpc
        from google.protobuf import json_format
        with tempfile.TemporaryDirectory() as tmp:
            stub_solver = pathlib.Path(tmp) / "stub-solve"
            stub_solver.write_text("#!/bin/sh\nexit 3\n")
            stub_solver.chmod(0o755)
            # Two malloc arenas, so that each of the dashboard's 40 threads touching its own
            # arena does not read as growth (measured: +45 MB with glibc's default, +21 MB so).
            os.environ["MALLOC_ARENA_MAX"] = "2"
            daemon, port = start_daemon(self.binary_dir, pathlib.Path(tmp), [
                f'users {{ name: "fuzz" token: "{FUZZ_TOKEN}" max_active_jobs: 100000 '
                'max_submissions_per_minute: 100000 max_study_members: 16 }',
                'dashboard { listen_address: "127.0.0.1:0" }'], solver_path=stub_solver)
            del os.environ["MALLOC_ARENA_MAX"]
            web_port = int(daemon.stdout.readline().rsplit(" ", 1)[1])
            try:
                channel = grpc.insecure_channel(f"127.0.0.1:{port}")
                metadata = [("authorization", f"Bearer {FUZZ_TOKEN}")]
                jobs = service_pb2_grpc.ImpactServiceStub(channel)
                studies = study_pb2_grpc.StudyServiceStub(channel)
                raw_submit = channel.unary_unary("/crater.v1.ImpactService/SubmitImpact",
                                                 request_serializer=lambda b: b,
                                                 response_deserializer=service_pb2.Job.FromString)
                jobs.ListJobs(service_pb2.ListJobsRequest(), metadata=metadata, timeout=10)
                start = proc_status(daemon.pid)
                tally, accepted = Tally(), []
                for n in range(SERVICE_CASES):
                    if n == SERVICE_CASES // 2:
                        before = proc_status(daemon.pid)  # warmed up: gRPC's threads, the allocator's arenas
                    case = self.generator.spec_case()
                    body = encoded(case.text)
                    request = b"\x0a" + self.varint(len(body)) + body
                    try:
                        job = raw_submit(request, metadata=metadata, timeout=CASE_TIMEOUT)
                        accepted.append(job.id)
                        judge(tally, case, f"accept {job.grains} {job.bed_hash}", self.scene_pb2, self.spec_fuzz)
                    except grpc.RpcError as e:
                        self.service_refusal(tally, case, e)
                for _ in range(max(SERVICE_CASES // 10, 1)):
                    case = self.generator.study_case()
                    try:
                        definition = json_format.Parse(case.text, study_pb2.StudyDefinition())
                    except (json_format.ParseError, ValueError, RecursionError):
                        tally.verdicts["study refused by the client's JSON parser"] += 1
                        continue
                    try:
                        study = studies.SubmitStudy(study_pb2.SubmitStudyRequest(study=definition),
                                                    metadata=metadata, timeout=CASE_TIMEOUT)
                        tally.verdicts["study accepted"] += 1
                        studies.CancelStudy(study_pb2.CancelStudyRequest(study_id=study.id),
                                            metadata=metadata, timeout=CASE_TIMEOUT)
                    except grpc.RpcError as e:
                        self.service_refusal(tally, case, e)
                self.settle(jobs, metadata, accepted)
                grpc_done = proc_status(daemon.pid)
                self.dashboard_framing(web_port)
                self.dashboard_fuzz(tally, web_port, accepted)
                self.settle(jobs, metadata, accepted)
                after = proc_status(daemon.pid)
                tally.report(f"gRPC and dashboard, seed {SEED}; RSS {start[0]} / {before[0]} / {grpc_done[0]} / "
                             f"{after[0]} kB, threads {start[1]} / {before[1]} / {grpc_done[1]} / {after[1]} "
                             "(start / half the gRPC cases / gRPC done / end)")
                self.assertEqual([], tally.problems[:20])
                self.assertIsNone(daemon.poll(), "craterd is still running")
                self.assertLess(after[0], before[0] + 48 * 1024, "daemon RSS grew by less than 48 MB once warm")
                self.assertLessEqual(after[1], before[1] + 8, "daemon threads are bounded")
                channel.close()
            finally:
                stop_daemon(daemon)

    @staticmethod
    def varint(n):
        out = b""
        while True:
            byte, n = n & 0x7F, n >> 7
            out += bytes([byte | (0x80 if n else 0)])
            if not n:
                return out

    def service_refusal(self, tally, case, error):
        import grpc
        code, message = error.code(), error.details() or ""
        if code == grpc.StatusCode.INVALID_ARGUMENT and message.startswith("request: "):
            tally.verdicts[f"{case.kind} refused: request not UTF-8"] += 1
            if not any(0xD800 <= ord(c) <= 0xDFFF for c in case.text):
                tally.problem(case, f"refused as not UTF-8: {message}")
            return
        judge(tally, case, f"refuse {code.value[0]} {message}", self.scene_pb2, self.spec_fuzz)

    def settle(self, jobs, metadata, ids, timeout=120.0):
        """Waits until every accepted job has ended (the stub solver fails them at once)."""
        from crater.v1 import service_pb2, events_pb2
        terminal = {events_pb2.SUCCEEDED, events_pb2.FAILED, events_pb2.CANCELLED}
        deadline = time.monotonic() + timeout
        for job_id in ids:
            while True:
                job = jobs.GetJob(service_pb2.GetJobRequest(job_id=job_id), metadata=metadata, timeout=10)
                if job.state in terminal:
                    break
                if time.monotonic() > deadline:
                    self.fail(f"job {job_id} did not end: {job}")
                time.sleep(0.05)

    def dashboard_framing(self, web_port):
        """Two framing bugs the fuzzer found (the answer to one request read as that of the next):
        an overlong HEAD got a body, and the body of a GET was read as a second request."""
        def exchange(request):
            with socket.create_connection(("127.0.0.1", web_port), timeout=CASE_TIMEOUT) as s:
                s.sendall(request)
                s.settimeout(1.0)
                answer = b""
                try:
                    while chunk := s.recv(65536):
                        answer += chunk
                except socket.timeout:
                    pass
                return answer
        head = exchange(b"HEAD /api/me?x=" + b"y" * 9000 + b" HTTP/1.1\r\nHost: a\r\n\r\n")
        self.expect(head.startswith(b"HTTP/1.1 414") and head.endswith(b"\r\n\r\n"),
                    f"an overlong HEAD is answered 414 without a body: {head[-60:]!r}")
        smuggled = b"GET /api/beds HTTP/1.1\r\nHost: a\r\n\r\n"
        get = exchange(b"GET /login HTTP/1.1\r\nHost: a\r\nContent-Length: %d\r\n\r\n" % len(smuggled) + smuggled)
        self.expect(get.startswith(b"HTTP/1.1 400") and get.count(b"HTTP/1.1 ") == 1,
                    f"a GET with a body is refused, its body not read as a request: {get.count(b'HTTP/1.1 ')} answers")

    def dashboard_fuzz(self, tally, web_port, job_ids):
        """Hostile requests: each answered within the timeout, never 5xx but 503."""
        rng = self.generator.rng
        web = http.client.HTTPConnection("127.0.0.1", web_port, timeout=CASE_TIMEOUT)
        web.request("POST", "/api/login", body=urllib.parse.urlencode({"token": FUZZ_TOKEN}),
                    headers={"Content-Type": "application/x-www-form-urlencoded"})
        login = web.getresponse()
        login.read()
        cookie = login.getheader("Set-Cookie", "").split(";", 1)[0]
        self.assertTrue(cookie, "logged in to the dashboard")
        ids = job_ids[:50] + ["", "0" * 16, "f" * 16, "F" * 16, "..", "%2e%2e", "../../etc/passwd", "ε" * 8,
                              "%00", "a" * 5000, "0123456789abcdeg", "-1", "%ff%fe"]
        files = ["result.h5", "summary.json", "crater.json", "result.xmf", "..", "%2e%2e%2fjobs.sqlite",
                 "spec.json", "events.log", "solver.err", "", "ε"]
        paths = ["/api/jobs/{id}", "/api/jobs/{id}/files/{file}", "/api/jobs/{id}/events", "/api/studies/{id}",
                 "/api/studies/{id}/table", "/jobs/{id}", "/studies/{id}", "/static/{file}", "/api/me",
                 "/api/jobs", "/api/beds", "/api/studies", "/{file}"]
        previous = []
        for n in range(SERVICE_CASES):
            template = rng.choice(paths)
            path = template.format(id=urllib.parse.quote(rng.choice(ids), safe="%./"),
                                   file=urllib.parse.quote(rng.choice(files), safe="%./"))
            if rng.random() < 0.2:
                path += "?" + rng.choice(["a=1", "token=" + FUZZ_TOKEN, "%zz", "x=" + "y" * 3000, "&&&="])
            method = rng.choice(["GET"] * 6 + ["POST", "POST", "PUT", "DELETE", "HEAD", "OPTIONS"])
            if "cancel" not in path and method == "POST" and rng.random() < 0.5:
                path = rng.choice(["/api/jobs/{}/cancel", "/api/studies/{}/cancel"]).format(
                    urllib.parse.quote(rng.choice(ids)[:64], safe="%./"))
            headers = {}
            if rng.random() < 0.8:
                headers["Cookie"] = rng.choice([cookie, cookie, "crater_session=" + "0" * 64, "crater_session=",
                                                "a=b; " + cookie, cookie + "x"])
            if rng.random() < 0.2:
                headers["Last-Event-ID"] = rng.choice(["0", "-1", "99999999999999999999999", "x", "1e3", " 3"])
            if rng.random() < 0.2:
                headers["Origin"] = rng.choice(["http://evil.example", "null", f"http://127.0.0.1:{web_port}"])
            body = rng.choice([None, None, "", "token=x", "{" * 1000, "a" * 100000]) if method != "GET" else None
            case = self.spec_fuzz.Case("http", f"{method} {path} {headers}", None, "http")
            try:
                web.request(method, path, body=body, headers=headers)
                response = web.getresponse()
                response.read()
                status = response.status
            except (OSError, http.client.HTTPException) as e:
                tally.verdicts["http connection error"] += 1
                tally.problem(case, f"{type(e).__name__}: {e} (after {' | '.join(previous)})")
                web.close()
                web = http.client.HTTPConnection("127.0.0.1", web_port, timeout=CASE_TIMEOUT)
                continue
            previous = previous[-3:] + [f"{case.text[:200]} [{len(body or '')} bytes] -> {status}"]
            tally.verdicts[f"http {status}"] += 1
            if status >= 500 and status != 503:
                tally.problem(case, f"status {status}")
        web.close()


if __name__ == "__main__":
    run_tests()
