"""The dashboard as an attacker sees it (issue 32), against a real craterd over loopback HTTP:
  - CSRF: cancel (and login) refuse a POST another site's page could make (a foreign or null
    Origin, a foreign Referer without Origin, Sec-Fetch-Site cross-site or same-site), and GET
    cannot cancel; the same origin's POST does;
  - session fixation: a session id the client chose is never adopted; each login gets a new id
    and ends the session the browser held; logout ends it for good;
  - cookie flags: HttpOnly, SameSite=Strict, Path=/, a lifetime, 256 random bits (Secure under
    TLS: py_dashboard_tls);
  - login rate limiting: after 10 failed logins in a minute from one address the next are 429
    with Retry-After, even with a good token, while other addresses log in;
  - path traversal on downloads and static files: never a file outside the job's four results;
  - oversized request lines, header lines, header counts and bodies: refused, the body unread;
  - slowloris: 60 clients sending a header line every 2 s do not keep others from being served;
  - every response, error or not, carries the security headers.
The daemon's solver is a stub that sleeps (a job to cancel, not physics)."""
import http.client
import os
import pathlib
import re
import socket
import tempfile
import threading
import time
import urllib.parse

from crater_test_support import CraterTestCase, TOKENS, run_tests, start_daemon, stop_daemon

SECURITY_HEADERS = {
    "Content-Security-Policy": "default-src 'none'",
    "X-Content-Type-Options": "nosniff",
    "X-Frame-Options": "DENY",
    "Referrer-Policy": "same-origin",
}
FORM = {"Content-Type": "application/x-www-form-urlencoded"}


class DashboardAttackerTest(CraterTestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        work = pathlib.Path(cls.tmp.name)
        solver = work / "sleeping-solve"
        # Sleeps with the job's arguments on its command line, so tearDownClass finds it.
        solver.write_text("#!/bin/sh\nexec /usr/bin/python3 -c 'import time; time.sleep(300)' \"$@\"\n")
        solver.chmod(0o755)
        cls.daemon, cls.port = start_daemon(cls.binary_dir, work, [
            'dashboard { listen_address: "127.0.0.1:0" }'], solver_path=solver)
        cls.web_port = int(cls.daemon.stdout.readline().rsplit(" ", 1)[1])
        cls.origin = f"http://127.0.0.1:{cls.web_port}"
        cls.responses = []  # (what, headers) of every answer, for the security headers

    @classmethod
    def tearDownClass(cls):
        stop_daemon(cls.daemon)
        for proc in pathlib.Path("/proc").iterdir():
            try:
                if proc.name.isdigit() and cls.tmp.name.encode() in (proc / "cmdline").read_bytes():
                    os.kill(int(proc.name), 9)
            except OSError:
                pass
        cls.tmp.cleanup()

    # --- helpers -------------------------------------------------------------------------
    def request(self, method, path, body=None, headers=None, source="127.0.0.1"):
        """(status, headers as a dict of lists, body) over a new connection."""
        connection = http.client.HTTPConnection("127.0.0.1", self.web_port, timeout=30,
                                                source_address=(source, 0))
        connection.request(method, path, body=body, headers=headers or {})
        response = connection.getresponse()
        data = response.read()
        connection.close()
        found = {}
        for name, value in response.getheaders():
            found.setdefault(name.lower(), []).append(value)
        self.responses.append((f"{method} {path[:80]} -> {response.status}", found))
        return response.status, found, data

    def raw(self, data, read_timeout=5.0):
        """Sends raw bytes, returns what came back until the server closed or went quiet."""
        with socket.create_connection(("127.0.0.1", self.web_port), timeout=30) as s:
            try:
                s.sendall(data)
            except OSError:
                pass  # the server may close before it has read everything
            s.settimeout(read_timeout)
            answer = b""
            try:
                while chunk := s.recv(65536):
                    answer += chunk
            except (socket.timeout, ConnectionResetError):
                pass
        head = answer.split(b"\r\n\r\n", 1)[0].decode("latin-1")
        found = {}
        for line in head.split("\r\n")[1:]:
            name, _, value = line.partition(":")
            found.setdefault(name.strip().lower(), []).append(value.strip())
        status = int(head.split(" ")[1]) if head.startswith("HTTP/1.1 ") else 0
        if status:
            self.responses.append((f"raw {data[:40]!r} -> {status}", found))
        return status, found, answer

    def login(self, user="alice", source="127.0.0.1", headers=None):
        status, found, _ = self.request("POST", "/api/login", urllib.parse.urlencode({"token": TOKENS[user]}),
                                        {**FORM, **(headers or {})}, source)
        self.assertEqual(status, 303, "logged in")
        cookie = found["set-cookie"][0]
        return cookie.split(";", 1)[0], cookie

    def submit(self):
        import grpc
        from crater.v1 import service_pb2, service_pb2_grpc
        spec = (pathlib.Path(self.source_dir) / "deploy" / "scenes" / "tiny.json").read_text()
        with grpc.insecure_channel(f"127.0.0.1:{self.port}") as channel:
            job = service_pb2_grpc.ImpactServiceStub(channel).SubmitImpact(
                service_pb2.SubmitImpactRequest(spec_json=spec),
                metadata=[("authorization", f"Bearer {TOKENS['alice']}")], timeout=30)
        return job.id

    def state(self, cookie, job_id):
        status, _, body = self.request("GET", f"/api/jobs/{job_id}", headers={"Cookie": cookie})
        self.assertEqual(status, 200, body[:200])
        return re.search(rb'"state": *"([A-Z_]+)"', body).group(1).decode()

    def setUp(self):
        sys_path = str(pathlib.Path(self.source_dir) / "client" / "python")
        import sys
        if sys_path not in sys.path:
            sys.path.insert(0, sys_path)
        from crater_client import _stubs  # noqa: F401  (the generated modules)

    # --- the attacks -----------------------------------------------------------------------
    def test_csrf_on_cancel(self):
        cookie, _ = self.login()
        job_id = self.submit()
        path = f"/api/jobs/{job_id}/cancel"
        foreign = [
            ({"Origin": "http://evil.example"}, "another origin"),
            ({"Origin": "null"}, "a null origin (sandboxed frame, file:)"),
            ({"Origin": f"http://127.0.0.1:{self.web_port}.evil.example"}, "an origin that only starts like ours"),
            ({"Referer": "http://evil.example/page"}, "another origin's Referer, no Origin"),
            ({"Sec-Fetch-Site": "cross-site"}, "Sec-Fetch-Site: cross-site"),
            ({"Sec-Fetch-Site": "same-site"}, "Sec-Fetch-Site: same-site (a sibling subdomain)"),
        ]
        for headers, what in foreign:
            status, _, body = self.request("POST", path, "", {"Cookie": cookie, **headers})
            self.expect(status == 403, f"cancel with {what} is refused: {status} {body[:100]!r}")
        status, _, _ = self.request("GET", path, headers={"Cookie": cookie})
        self.expect(status in (404, 405), f"GET cannot cancel: {status}")
        status, _, _ = self.request("POST", path, "", {"Origin": self.origin})
        self.expect(status == 401, f"cancel without a session is 401: {status}")
        self.expect(self.state(cookie, job_id) in ("QUEUED", "RUNNING"), "the job was not cancelled by any of them")
        status, _, body = self.request("POST", "/api/login", urllib.parse.urlencode({"token": TOKENS["alice"]}),
                                       {**FORM, "Origin": "http://evil.example"})
        self.expect(status == 403, f"a cross-origin login (login CSRF) is refused: {status}")
        status, _, body = self.request("POST", path, "", {"Cookie": cookie, "Origin": self.origin,
                                                         "Sec-Fetch-Site": "same-origin",
                                                         "Referer": self.origin + "/jobs/" + job_id})
        self.expect(status == 200, f"the page's own cancel works: {status} {body[:100]!r}")

    def test_session_fixation(self):
        chosen = "crater_session=" + "ab" * 32
        status, found, _ = self.request("POST", "/api/login", urllib.parse.urlencode({"token": TOKENS["alice"]}),
                                        {**FORM, "Cookie": chosen})
        issued = found["set-cookie"][0].split(";", 1)[0]
        self.expect(status == 303 and issued != chosen, "login issues its own id, not the one the client sent")
        status, _, _ = self.request("GET", "/api/me", headers={"Cookie": chosen})
        self.expect(status == 401, f"the client's chosen id does not log in: {status}")
        status, _, _ = self.request("GET", "/api/me", headers={"Cookie": issued})
        self.expect(status == 200, "the issued one does")
        # Logging in again from a browser holding a session replaces that session.
        status, found, _ = self.request("POST", "/api/login", urllib.parse.urlencode({"token": TOKENS["bob"]}),
                                        {**FORM, "Cookie": issued})
        second = found["set-cookie"][0].split(";", 1)[0]
        self.expect(second != issued, "a second login gets a new id")
        status, _, _ = self.request("GET", "/api/me", headers={"Cookie": issued})
        self.expect(status == 401, f"the session it replaced is over: {status}")
        status, _, body = self.request("GET", "/api/me", headers={"Cookie": second})
        self.expect(status == 200 and b"bob" in body, "the new one is bob's")
        status, found, _ = self.request("POST", "/api/logout", "", {"Cookie": second})
        self.expect(status == 303 and "Max-Age=0" in found["set-cookie"][0], "logout clears the cookie")
        status, _, _ = self.request("GET", "/api/me", headers={"Cookie": second})
        self.expect(status == 401, f"a logged-out id is refused if replayed: {status}")

    def test_cookie_flags(self):
        value, cookie = self.login()
        flags = [part.strip() for part in cookie.split(";")[1:]]
        self.expect("HttpOnly" in flags, f"HttpOnly: {cookie}")
        self.expect("SameSite=Strict" in flags, f"SameSite=Strict: {cookie}")
        self.expect("Path=/" in flags, f"Path=/: {cookie}")
        self.expect(any(re.fullmatch(r"Max-Age=\d+", f) for f in flags), f"a lifetime: {cookie}")
        self.expect("Secure" not in flags, "no Secure over plain HTTP (it is set under TLS: py_dashboard_tls)")
        session = value.split("=", 1)[1]
        self.expect(re.fullmatch(r"[0-9a-f]{64}", session) is not None, "the id is 256 bits as hex")
        self.expect(session != self.login()[0].split("=", 1)[1], "two logins, two ids")

    def test_login_rate_limit(self):
        wrong = urllib.parse.urlencode({"token": "wrong-token-0123456789"})
        for attempt in range(10):
            status, found, _ = self.request("POST", "/api/login", wrong, FORM, source="127.0.0.2")
            self.assertEqual((status, found.get("location")), (303, ["/login?failed=1"]), f"attempt {attempt + 1}")
        status, found, body = self.request("POST", "/api/login", wrong, FORM, source="127.0.0.2")
        self.expect(status == 429 and int(found.get("retry-after", ["0"])[0]) > 0,
                    f"the 11th failed login in a minute is 429 with Retry-After: {status} {body[:120]!r}")
        good = urllib.parse.urlencode({"token": TOKENS["alice"]})
        status, found, _ = self.request("POST", "/api/login", good, FORM, source="127.0.0.2")
        self.expect(status == 429 and "set-cookie" not in found,
                    f"then even a good token gets no session from that address (no oracle): {status}")
        status, _, _ = self.request("POST", "/api/login", good, FORM, source="127.0.0.3")
        self.expect(status == 303, f"another address still logs in: {status}")
        status, _, _ = self.request("GET", "/healthz", source="127.0.0.2")
        self.expect(status == 200, "and the limited address is still served otherwise")

    def test_path_traversal(self):
        cookie, _ = self.login()
        job_id = self.submit()
        secrets = [b"SQLite format 3", b"token", b"root:"]
        attempts = [f"/api/jobs/{job_id}/files/{name}" for name in [
            "..%2f..%2fjobs.sqlite", "%2e%2e%2f%2e%2e%2fjobs.sqlite", "%252e%252e%252fjobs.sqlite",
            "..\\..\\jobs.sqlite", "spec.json", "events.log", "solver.err", "result.h5%00.json",
            "/etc/passwd", "%2fetc%2fpasswd"]] + [
            f"/api/jobs/..%2f..%2fjobs.sqlite/files/result.h5", "/api/jobs/../../craterd.conf",
            "/static/..%2fcraterd.conf", "/static/%2e%2e%2f%2e%2e%2fetc%2fpasswd", "/static/../../etc/passwd",
            "/../../etc/passwd", "/static/....//....//etc/passwd", "/%2e%2e/%2e%2e/etc/passwd",
            "/jobs/..%2f..%2fcraterd.conf", "/static/index.html%00.png"]
        for path in attempts:
            status, _, body = self.request("GET", path, headers={"Cookie": cookie})
            leaked = [s for s in secrets if s in body]
            self.expect(status in (400, 403, 404, 409) and not leaked,
                        f"{path}: {status}, nothing outside the results ({leaked})")
        status, _, body = self.raw(b"GET http://127.0.0.1/../../etc/passwd HTTP/1.1\r\nHost: a\r\n\r\n")
        self.expect(b"root:" not in body and status != 200, f"an absolute URI with dots: {status}")

    def test_oversized_requests(self):
        status, _, _ = self.raw(b"GET /login?" + b"a" * 20000 + b" HTTP/1.1\r\nHost: a\r\n\r\n")
        self.expect(status == 414, f"a 20 kB request line is 414: {status}")
        status, _, _ = self.raw(b"GET /login HTTP/1.1\r\nHost: a\r\nX-Big: " + b"b" * 20000 + b"\r\n\r\n")
        self.expect(status in (400, 431), f"a 20 kB header line is refused: {status}")
        many = b"".join(b"X-H%d: %s\r\n" % (i, b"v" * 90) for i in range(2000))
        status, _, _ = self.raw(b"GET /login HTTP/1.1\r\nHost: a\r\n" + many + b"\r\n")
        self.expect(status in (400, 431), f"2000 header lines (200 kB) are refused: {status}")
        started = time.monotonic()
        status, _, _ = self.raw(b"POST /api/login HTTP/1.1\r\nHost: a\r\nContent-Type: application/x-www-form-"
                                b"urlencoded\r\nContent-Length: 1073741824\r\n\r\ntoken=", read_timeout=10)
        self.expect(status == 413 and time.monotonic() - started < 10,
                    f"a 1 GiB body is refused at once without being read: {status}")
        status, _, _ = self.raw(b"POST /api/jobs/0000000000000000/cancel HTTP/1.1\r\nHost: a\r\n"
                                b"Content-Length: 2000000\r\n\r\n" + b"x" * 2000000, read_timeout=10)
        self.expect(status == 413, f"a 2 MB body to cancel is 413: {status}")
        status, _, _ = self.raw(b"POST /api/login HTTP/1.1\r\nHost: a\r\nTransfer-Encoding: chunked\r\n\r\n" +
                                b"".join(b"10000\r\n" + b"x" * 65536 + b"\r\n" for _ in range(40)) + b"0\r\n\r\n",
                                read_timeout=10)
        self.expect(status in (411, 413), f"a 2.6 MB chunked body is refused (411: only bodies of a stated length): {status}")
        status, _, _ = self.request("GET", "/healthz")
        self.expect(status == 200, "and the dashboard still answers")

    def test_slowloris(self):
        stop = threading.Event()
        slow = []
        for _ in range(60):
            s = socket.create_connection(("127.0.0.1", self.web_port), timeout=30)
            s.sendall(b"GET /login HTTP/1.1\r\nHost: a\r\n")
            slow.append(s)

        def dribble():
            n = 0
            while not stop.wait(2.0):
                n += 1
                for s in slow:
                    try:
                        s.sendall(b"X-Slow-%d: 1\r\n" % n)
                    except OSError:
                        pass
        feeder = threading.Thread(target=dribble, daemon=True)
        feeder.start()
        try:
            time.sleep(3.0)
            timings = []
            for path in ["/healthz", "/login", "/healthz"]:
                started = time.monotonic()
                try:
                    status, _, _ = self.request("GET", path)
                except OSError as e:
                    status = f"{type(e).__name__}"
                timings.append((path, status, time.monotonic() - started))
                time.sleep(2.0)
            print("beside 60 slow clients:", timings, flush=True)
            self.expect(all(status == 200 and seconds < 3.0 for _, status, seconds in timings),
                        f"60 slow clients keep nobody else waiting: {timings}")
        finally:
            stop.set()
            feeder.join()
            for s in slow:
                s.close()
        status, _, _ = self.request("GET", "/healthz")
        self.expect(status == 200, "served once they are gone")

    def test_zz_security_headers_on_every_response(self):
        # Runs last (unittest sorts by name): every answer the other tests got, and a few more.
        for method, path in [("GET", "/nope"), ("DELETE", "/api/jobs"), ("PUT", "/login"), ("GET", "/api/me"),
                             ("GET", "/static/nope.js"), ("GET", "/jobs/zz"), ("OPTIONS", "/")]:
            self.request(method, path)
        self.raw(b"GARBAGE\r\n\r\n")
        self.raw(b"GET /login HTTP/1.1\r\nHost: a\r\nContent-Length: 5\r\n\r\nhello")
        missing = []
        for what, found in self.responses:
            for name, value in SECURITY_HEADERS.items():
                if not any(v.startswith(value) for v in found.get(name.lower(), [])):
                    missing.append(f"{what}: {name}")
        print(f"{len(self.responses)} responses checked for {', '.join(SECURITY_HEADERS)}", flush=True)
        self.expect(len(self.responses) > 5 and not missing, f"every response has them: {missing[:10]}")


if __name__ == "__main__":
    run_tests()
