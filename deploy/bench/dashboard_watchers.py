#!/usr/bin/python3
"""Does watching from the browser slow the solver? (issue 18) Runs the same impact on the same
prepared bed with no watcher and with N Server-Sent-Event watchers attached through craterd's
web dashboard (each an HTTP client holding /api/jobs/ID/events open from submission to the
job's end, as a browser's EventSource does), alternating A B A B ... in one daemon, and prints
each run's impact wall time (the solver's own wall_seconds of the impact phase), its CPU
seconds, the job's start-to-finish time, the CPU seconds craterd itself and the watchers (this
process) spent during the run, and the ratios B/A with their spread: per pair (B_i/A_i) and of
the means. A benchmark, not a test: nothing here fails on timing.

craterd is started from --build with a config in --out (loopback ports, one user, one rank per
job, one job at a time); the bed is prepared once first (a BED job), so every run loads it.

usage: deploy/bench/dashboard_watchers.py [--scene deploy/scenes/tiny.json] [--watchers 20]
                                          [--pairs 3] [--build build] [--out out/dashboard_watchers]
"""
import argparse
import http.client
import json
import os
import pathlib
import shutil
import statistics
import sys
import threading
import time
import urllib.parse

import bench_daemon
from bench_daemon import TOKEN

ROOT = pathlib.Path(__file__).resolve().parents[2]


def log_in(web_port):
    """The session cookie the dashboard's login form sets."""
    connection = http.client.HTTPConnection("127.0.0.1", web_port, timeout=30)
    connection.request("POST", "/api/login", urllib.parse.urlencode({"token": TOKEN}),
                       {"Content-Type": "application/x-www-form-urlencoded"})
    response = connection.getresponse()
    cookie = response.getheader("Set-Cookie", "")
    connection.close()
    if response.status != 303 or not cookie:
        raise SystemExit("dashboard login failed")
    return cookie.split(";", 1)[0]


class Watcher(threading.Thread):
    """One browser-like SSE client: holds the job's event stream open until the server ends it
    (after the terminal event), resuming after the last id if the connection breaks."""

    def __init__(self, web_port, cookie, job_id):
        super().__init__(daemon=True)
        self.web_port, self.cookie, self.job_id = web_port, cookie, job_id
        self.last_id, self.events, self.connects, self.error = 0, 0, 0, None

    def run(self):
        try:
            while self.stream_once():
                time.sleep(0.5)
        except Exception as e:  # reported, never fatal: the measurement is the solver's time
            self.error = repr(e)

    def stream_once(self):
        """Reads one connection; True when it should reconnect."""
        connection = http.client.HTTPConnection("127.0.0.1", self.web_port, timeout=120)
        headers = {"Cookie": self.cookie, "Accept": "text/event-stream"}
        if self.last_id:
            headers["Last-Event-ID"] = str(self.last_id)
        connection.request("GET", f"/api/jobs/{self.job_id}/events", headers=headers)
        response = connection.getresponse()
        self.connects += 1
        if response.status != 200:
            connection.close()
            return False  # 204: the job ended and nothing is left
        for raw in response:
            line = raw.decode().rstrip("\n")
            if line.startswith("id: "):
                self.last_id = int(line[4:])
                self.events += 1
        connection.close()
        return False


def cpu_seconds(pid):
    """User + system CPU seconds of a process so far (/proc/PID/stat, all its threads)."""
    fields = pathlib.Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def run_once(client, spec, daemon_pid, web_port, cookie, watchers):
    """One impact with this many watchers; returns its figures."""
    daemon_cpu, own_cpu = cpu_seconds(daemon_pid), cpu_seconds(os.getpid())
    job = client.submit(spec)
    clients = [Watcher(web_port, cookie, job.id) for _ in range(watchers)]
    for w in clients:
        w.start()
    job.wait()
    for w in clients:
        w.join(timeout=120)
    daemon_cpu, own_cpu = cpu_seconds(daemon_pid) - daemon_cpu, cpu_seconds(os.getpid()) - own_cpu
    if job.state != "SUCCEEDED":
        raise SystemExit(f"job {job.id} ended {job.state}: {job.info.reason}")
    s = job.summary()
    span = job.info.finish_time.ToNanoseconds() - job.info.start_time.ToNanoseconds()
    complete = sum(1 for w in clients if w.last_id == job.info.last_seq and not w.error)
    return {"job": job.id, "watchers": watchers, "impact_wall_s": s.wall_seconds,
            "impact_cpu_s": s.cpu_seconds, "job_s": span * 1e-9, "steps": s.steps,
            "events": job.info.last_seq, "complete_watchers": complete,
            "craterd_cpu_s": daemon_cpu, "watchers_cpu_s": own_cpu,
            "errors": [w.error for w in clients if w.error]}


def mean_sd(values):
    return statistics.mean(values), (statistics.stdev(values) if len(values) > 1 else 0.0)


def report(runs, watchers):
    print(f"\n{'run':>3} {'watchers':>8} {'impact wall s':>13} {'impact CPU s':>12} {'job s':>7} "
          f"{'craterd CPU s':>13} {'watchers CPU s':>14} {'events':>6} {'watchers got all':>16}")
    for i, r in enumerate(runs):
        print(f"{i + 1:>3} {r['watchers']:>8} {r['impact_wall_s']:>13.2f} {r['impact_cpu_s']:>12.2f} "
              f"{r['job_s']:>7.2f} {r['craterd_cpu_s']:>13.2f} {r['watchers_cpu_s']:>14.2f} "
              f"{r['events']:>6} {r['complete_watchers']:>8} / {r['watchers']}")
    a = [r for r in runs if r["watchers"] == 0]
    b = [r for r in runs if r["watchers"] == watchers]
    for key, label in [("impact_wall_s", "impact wall"), ("impact_cpu_s", "impact CPU"), ("job_s", "job")]:
        (ma, sa), (mb, sb) = mean_sd([r[key] for r in a]), mean_sd([r[key] for r in b])
        pairs = [rb[key] / ra[key] for ra, rb in zip(a, b)]
        # The ratio of the means with its standard error by propagation over the runs.
        se = (mb / ma) * ((sa / ma) ** 2 / len(a) + (sb / mb) ** 2 / len(b)) ** 0.5
        print(f"{label:>11}: 0 watchers {ma:.2f} ± {sa:.2f} s, {watchers} watchers {mb:.2f} ± {sb:.2f} s "
              f"(mean ± sd); ratio of means {mb / ma:.3f} ± {se:.3f} (se); per pair "
              + ", ".join(f"{p:.3f}" for p in pairs) + f" (min {min(pairs):.3f}, max {max(pairs):.3f})")
    # What the watching itself costs the machine (which the solver shares): no ratio, A's is ~0.
    for key, label in [("craterd_cpu_s", "craterd CPU"), ("watchers_cpu_s", "watchers CPU")]:
        (ma, sa), (mb, sb) = mean_sd([r[key] for r in a]), mean_sd([r[key] for r in b])
        print(f"{label:>12}: 0 watchers {ma:.3f} ± {sa:.3f} s, {watchers} watchers {mb:.3f} ± {sb:.3f} s per run")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scene", default=str(ROOT / "deploy" / "scenes" / "tiny.json"))
    parser.add_argument("--watchers", type=int, default=20)
    parser.add_argument("--pairs", type=int, default=3, help="A B pairs (at least 2)")
    parser.add_argument("--build", default=str(ROOT / "build"))
    parser.add_argument("--out", default=str(ROOT / "out" / "dashboard_watchers"))
    args = parser.parse_args()
    if args.pairs < 2:
        parser.error("--pairs: at least 2")
    build, out = pathlib.Path(args.build).resolve(), pathlib.Path(args.out).resolve()
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    sys.path.insert(0, str(ROOT / "client" / "python"))
    from crater_client import Client

    spec = json.loads(pathlib.Path(args.scene).read_text())
    config = bench_daemon.write_config(out, build / "solver" / "crater-solve", [
        f'dashboard {{ listen_address: "127.0.0.1:0" max_event_streams: {args.watchers + 8} }}'])
    daemon, grpc_port, web_port = bench_daemon.start(build / "server" / "craterd", config,
                                                     out / "craterd.log", dashboard=True)
    try:
        client = Client(f"127.0.0.1:{grpc_port}", TOKEN, timeout=600)
        print("preparing the bed once ...", flush=True)
        bed = client.prepare_bed(spec).wait()
        if bed.state != "SUCCEEDED":
            raise SystemExit(f"bed preparation ended {bed.state}: {bed.info.reason}")
        cookie = log_in(web_port)
        runs = []
        for i in range(2 * args.pairs):
            watchers = 0 if i % 2 == 0 else args.watchers
            runs.append(run_once(client, spec, daemon.pid, web_port, cookie, watchers))
            r = runs[-1]
            print(f"run {i + 1}: {watchers} watchers, impact {r['impact_wall_s']:.2f} s wall, "
                  f"{r['impact_cpu_s']:.2f} s CPU, job {r['job_s']:.2f} s", flush=True)
            for error in r["errors"]:
                print("  watcher error:", error)
        report(runs, args.watchers)
        (out / "runs.json").write_text(json.dumps(runs, indent=1) + "\n")
    finally:
        daemon.terminate()
        daemon.wait(timeout=60)


if __name__ == "__main__":
    main()
