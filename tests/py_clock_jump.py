"""A wall clock that jumps (issue 32): craterd run under libfaketime (Debian's faketime) with the
wall clock (CLOCK_REALTIME) stepped back an hour and then forward a day while jobs queue, run and
are cancelled, and the monotonic clock left alone (DONT_FAKE_MONOTONIC=1), as an NTP step or an
operator's `date -s` does. Durations in craterd are measured on the monotonic clock, so:
  - WatchJob's heartbeats keep their interval through both jumps;
  - a cancelled solver that ignores SIGTERM is killed after cancel_grace_seconds, not an hour or
    a day later (or at once);
  - queued jobs keep starting (the scheduler's waits), and submissions are not refused by the
    per-minute limit when the clock goes back;
  - a dashboard session is not ended by a day's jump (its lifetime is monotonic);
  - each job's events keep their seqs in order (their wall-clock times follow the jumps).
Skipped, saying so, when libfaketime is not installed. The solver is a stub that sleeps and
ignores SIGTERM: what is under test is the daemon's clocks."""
import http.client
import os
import pathlib
import tempfile
import threading
import time
import urllib.parse

from crater_test_support import CraterTestCase, TOKENS, run_tests, start_daemon, stop_daemon

LIBFAKETIME = pathlib.Path("/usr/lib/x86_64-linux-gnu/faketime/libfaketimeMT.so.1")
HEARTBEAT = 1.0
GRACE = 3.0


class ClockJumpTest(CraterTestCase):
    def test_clock_jump(self):
        if not LIBFAKETIME.exists():
            self.skipTest(f"libfaketime is not installed ({LIBFAKETIME}; Debian: apt install faketime)")
        import sys
        sys.path.insert(0, str(pathlib.Path(self.source_dir) / "client" / "python"))
        from crater_client import _stubs  # noqa: F401
        import grpc
        from crater.v1 import events_pb2, service_pb2, service_pb2_grpc
        with tempfile.TemporaryDirectory() as tmp:
            work = pathlib.Path(tmp)
            offset = work / "offset"
            offset.write_text("+0\n")
            # The stub: sleeps as long as the file "duration" says when it starts, ignoring SIGTERM,
            # and says so in "ready" once its handler is in place.
            # (Python's sleep fails under libfaketime's clock_nanosleep: the stub runs without it.)
            solver = work / "stubborn-solve"
            solver.write_text(f"#!/bin/sh\nexec env -u LD_PRELOAD /usr/bin/python3 {work / 'stub.py'} \"$@\"\n")
            (work / "stub.py").write_text("import pathlib, signal, sys, time\n"
                              "work = pathlib.Path(sys.argv[0]).parent\n"
                              "seconds = float((work / 'duration').read_text())\n"
                              "signal.signal(signal.SIGTERM, signal.SIG_IGN)\n"
                              "(work / 'ready').write_text(' '.join(sys.argv))\n"
                              "time.sleep(seconds)\n")
            solver.chmod(0o755)
            duration, ready = work / "duration", work / "ready"

            def started(seconds, submit):
                """Submits with the stub set to sleep `seconds`; returns once its solver runs."""
                duration.write_text(str(seconds))
                ready.unlink(missing_ok=True)
                job = submit()
                give_up = time.monotonic() + 60
                while not ready.exists() and time.monotonic() < give_up:
                    time.sleep(0.05)
                self.assertTrue(ready.exists(), "the stub solver started")
                return job
            saved = dict(os.environ)
            os.environ.update({"LD_PRELOAD": str(LIBFAKETIME), "FAKETIME_TIMESTAMP_FILE": str(offset),
                               "FAKETIME_NO_CACHE": "1", "DONT_FAKE_MONOTONIC": "1"})
            try:
                daemon, port = start_daemon(self.binary_dir, work, [
                    f"cancel_grace_seconds: {GRACE}", 'dashboard { listen_address: "127.0.0.1:0" }'],
                    solver_path=solver)
            finally:
                os.environ.clear()
                os.environ.update(saved)
            web_port = int(daemon.stdout.readline().rsplit(" ", 1)[1])
            channel = grpc.insecure_channel(f"127.0.0.1:{port}")
            stub = service_pb2_grpc.ImpactServiceStub(channel)
            meta = [("authorization", f"Bearer {TOKENS['alice']}")]
            spec = (pathlib.Path(self.source_dir) / "deploy" / "scenes" / "tiny.json").read_text()
            try:
                def jump(text):
                    offset.write_text(text + "\n")
                    print(f"wall clock now {text} s off", flush=True)

                # The dashboard session, made before the jumps.
                web = http.client.HTTPConnection("127.0.0.1", web_port, timeout=30)
                web.request("POST", "/api/login", urllib.parse.urlencode({"token": TOKENS["alice"]}),
                            {"Content-Type": "application/x-www-form-urlencoded"})
                login = web.getresponse()
                login.read()
                cookie = login.getheader("Set-Cookie").split(";", 1)[0]

                def submit():
                    return stub.SubmitImpact(service_pb2.SubmitImpactRequest(spec_json=spec), metadata=meta,
                                             timeout=30)

                # A job that runs 8 s, watched through both jumps.
                first = started(8, submit)
                duration.write_text("0.5")
                beats, events = [], []

                def watch():
                    for r in stub.WatchJob(service_pb2.WatchJobRequest(job_id=first.id), metadata=meta, timeout=120):
                        if r.HasField("heartbeat"):
                            beats.append(time.monotonic())
                        else:
                            events.append(r.event)
                watcher = threading.Thread(target=watch)
                watcher.start()
                # Queue more behind it, jump back an hour, then forward a day.
                queued = [submit().id for _ in range(3)]
                time.sleep(1.5)
                jump("-3600")
                time.sleep(2.5)
                jump("+86400")
                watcher.join(timeout=120)
                self.expect(not watcher.is_alive(), "the watch of the first job ended")
                self.expect([e.seq for e in events] == list(range(1, len(events) + 1)),
                            f"its events in seq order across the jumps: {[e.seq for e in events]}")
                times = [round(e.unix_time_s - events[0].unix_time_s) for e in events]
                print("event wall-clock times relative to the first:", times, flush=True)
                gaps = [b - a for a, b in zip(beats, beats[1:])]
                self.expect(len(beats) >= 2 and max(gaps) < 3 * HEARTBEAT + 1,
                            f"heartbeats kept their {HEARTBEAT} s interval: {[round(g, 2) for g in gaps]}")

                # The queued jobs start and end one after another (the scheduler's waits).
                deadline = time.monotonic() + 120
                states = {}
                while time.monotonic() < deadline:
                    states = {i: stub.GetJob(service_pb2.GetJobRequest(job_id=i), metadata=meta, timeout=30).state
                              for i in queued}
                    if all(s != events_pb2.QUEUED and s != events_pb2.RUNNING for s in states.values()):
                        break
                    time.sleep(0.5)
                self.expect(all(s != events_pb2.QUEUED and s != events_pb2.RUNNING for s in states.values()),
                            f"the queued jobs ran after the jumps: {states}")

                # A cancelled solver that ignores SIGTERM: killed after the grace, with the clock
                # going back an hour in between.
                job = started(300, submit)
                cancelled_at = time.monotonic()
                stub.CancelJob(service_pb2.CancelJobRequest(job_id=job.id), metadata=meta, timeout=30)
                time.sleep(0.5)
                jump("-3600")
                while stub.GetJob(service_pb2.GetJobRequest(job_id=job.id), metadata=meta,
                                  timeout=30).state == events_pb2.RUNNING and time.monotonic() < cancelled_at + 60:
                    time.sleep(0.1)
                took = time.monotonic() - cancelled_at
                state = stub.GetJob(service_pb2.GetJobRequest(job_id=job.id), metadata=meta, timeout=30).state
                self.expect(state == events_pb2.CANCELLED and GRACE - 0.5 < took < GRACE + 5,
                            f"the stubborn solver was killed after the {GRACE} s grace: "
                            f"{events_pb2.JobState.Name(state)} in {took:.1f} s")

                # Submissions after the clock went back are not held by the per-minute window.
                extra = [submit().id for _ in range(2)]
                for i in extra:
                    stub.CancelJob(service_pb2.CancelJobRequest(job_id=i), metadata=meta, timeout=30)
                self.expect(len(extra) == 2, "submissions are accepted after the clock went back")

                # The dashboard session made a (wall-clock) day and more ago still holds.
                jump("+172800")
                web = http.client.HTTPConnection("127.0.0.1", web_port, timeout=30)
                web.request("GET", "/api/me", headers={"Cookie": cookie})
                me = web.getresponse()
                me.read()
                self.expect(me.status == 200, f"the dashboard session outlived two days of wall clock: {me.status}")
                channel.close()
            finally:
                offset.write_text("+0\n")
                stop_daemon(daemon)
                for proc in pathlib.Path("/proc").iterdir():
                    try:
                        if proc.name.isdigit() and tmp.encode() in (proc / "cmdline").read_bytes():
                            os.kill(int(proc.name), 9)
                    except OSError:
                        pass


if __name__ == "__main__":
    run_tests()
