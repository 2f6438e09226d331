#!/usr/bin/python3
"""A soak of craterd (issue 32): --minutes (default 30) of mixed traffic against one daemon with
real crater-solve runs, sampling the daemon's resident memory, threads and open file
descriptors every --sample-seconds (default 60) into soak.csv, plotted into soak.png.

The traffic, each kind in its own thread at its own pace (two users, alice and bob):
  submit    an impact every ~2 s, most of them the cheapest the service admits on tiny's bed
            (0.5 ms of impact), one in ten tiny's 30 ms; never more than 20 queued at once
  watch     WatchJob of a recent job from its start to its end (gRPC), three at a time, every
            event once and in order
  sse       the dashboard's event stream of a recent job to its end, two at a time
  cancel    a queued or running job every ~15 s
  list      ListJobs page by page and GetJob of a few, every ~1 s
  download  DownloadResult of a finished impact every ~3 s, its SHA-256 against the store's
  dashboard log in, the pages, /api/jobs, /api/beds, a job and its summary.json, log out
At the end the queue drains, and it checks: every accepted job ended, every download's checksum
equalled the store's, every watch got contiguous events, no request failed; and that the
daemon's memory, threads and descriptors stayed bounded (the last third of the samples against
the middle third: RSS within --rss-growth-mb, threads and fds within 20). Exit 0 when all hold.

usage: deploy/soak/soak.py [--minutes 30] [--sample-seconds 60] [--build build]
                           [--out out/soak]
A short check of the script itself: --minutes 3 --sample-seconds 15.
"""
import argparse
import csv
import hashlib
import http.client
import json
import os
import pathlib
import random
import subprocess
import sys
import threading
import time
import urllib.parse

ROOT = pathlib.Path(__file__).resolve().parents[2]
TOKENS = {"alice": "alice-soak-token-0123456789", "bob": "bob-soak-token-0123456789"}
TERMINAL = {"SUCCEEDED", "FAILED", "CANCELLED"}


def spec(max_time):
    scene = json.loads((ROOT / "deploy" / "scenes" / "tiny.json").read_text())
    scene["stop"]["max_time"] = max_time
    scene["stop"]["rest_duration"] = min(scene["stop"]["rest_duration"], 0.4 * max_time)
    return json.dumps(scene)


def start_daemon(build, out):
    config = out / "craterd.conf"
    config.write_text("\n".join([
        'listen_address: "127.0.0.1:0"',
        f'data_dir: "{out / "data"}"',
        f'solver_path: "{build / "solver" / "crater-solve"}"',
        "ranks_per_job: 1", "max_concurrent_jobs: 2", "heartbeat_seconds: 2",
        "default_max_active_jobs: 100", "default_max_submissions_per_minute: 120",
        *[f'users {{ name: "{n}" token: "{t}" }}' for n, t in TOKENS.items()],
        'dashboard { listen_address: "127.0.0.1:0" }',
    ]) + "\n")
    log = open(out / "craterd.log", "w")
    daemon = subprocess.Popen([str(build / "server" / "craterd"), "--config", str(config)],
                              stdout=subprocess.PIPE, stderr=log, text=True)
    ports = []
    for line in daemon.stdout:
        if "port" in line:
            ports.append(int(line.rsplit(" ", 1)[1]))
        if len(ports) == 2:
            return daemon, ports[0], ports[1]
    raise SystemExit(f"craterd did not start: see {out / 'craterd.log'}")


def process_sample(pid):
    status = dict(line.split(":", 1) for line in pathlib.Path(f"/proc/{pid}/status").read_text().splitlines())
    return (int(status["VmRSS"].split()[0]), int(status["Threads"]),
            len(os.listdir(f"/proc/{pid}/fd")))


class Soak:
    def __init__(self, grpc_port, web_port, minutes):
        sys.path.insert(0, str(ROOT / "client" / "python"))
        from crater_client import _stubs  # noqa: F401  (the generated modules)
        import grpc
        from crater.v1 import events_pb2, service_pb2, service_pb2_grpc
        self.grpc, self.pb, self.ev = grpc, service_pb2, events_pb2
        self.channel = grpc.insecure_channel(f"127.0.0.1:{grpc_port}")
        self.stub = service_pb2_grpc.ImpactServiceStub(self.channel)
        self.web_port = web_port
        self.until = time.monotonic() + 60 * minutes
        self.lock = threading.Lock()
        self.jobs = {}  # id -> owner
        self.counts = {k: 0 for k in ["submitted", "watches", "sse", "cancels", "lists", "downloads",
                                      "pages", "errors"]}
        self.problems = []
        self.specs = {"noop": spec(5e-4), "tiny": spec(0.03)}

    def meta(self, owner):
        return [("authorization", f"Bearer {TOKENS[owner]}")]

    def count(self, what, n=1):
        with self.lock:
            self.counts[what] += n

    def problem(self, what):
        with self.lock:
            self.counts["errors"] += 1
            self.problems.append(what)
        print("PROBLEM", what, flush=True)

    def recent(self, n=10):
        with self.lock:
            return list(self.jobs.items())[-n:]

    def running(self):
        return time.monotonic() < self.until

    def loop(self, pace, body):
        while self.running():
            try:
                body()
            except self.grpc.RpcError as e:
                self.problem(f"{body.__name__}: {e.code().name} {e.details()}")
            except (OSError, http.client.HTTPException, ValueError, KeyError) as e:
                self.problem(f"{body.__name__}: {type(e).__name__} {e}")
            time.sleep(random.uniform(0.5, 1.5) * pace)

    def job(self, job_id, owner):
        return self.stub.GetJob(self.pb.GetJobRequest(job_id=job_id), metadata=self.meta(owner), timeout=30)

    def submit(self):
        owner = random.choice(list(TOKENS))
        queued = self.stub.ListJobs(self.pb.ListJobsRequest(state=self.ev.QUEUED), metadata=self.meta(owner),
                                    timeout=30)
        if len(queued.jobs) >= 10:
            return
        kind = "tiny" if random.random() < 0.1 else "noop"
        job = self.stub.SubmitImpact(self.pb.SubmitImpactRequest(spec_json=self.specs[kind]),
                                     metadata=self.meta(owner), timeout=30)
        with self.lock:
            self.jobs[job.id] = owner
        self.count("submitted")

    def watch(self):
        for job_id, owner in random.sample(self.recent(), min(1, len(self.recent()))):
            seqs = []
            for response in self.stub.WatchJob(self.pb.WatchJobRequest(job_id=job_id), metadata=self.meta(owner),
                                               timeout=600):
                if response.HasField("event"):
                    seqs.append(response.event.seq)
            if seqs != list(range(1, len(seqs) + 1)):
                self.problem(f"watch of {job_id}: seqs {seqs[:5]}... not 1, 2, ...")
            self.count("watches")

    def cancel(self):
        for job_id, owner in random.sample(self.recent(5), min(1, len(self.recent(5)))):
            try:
                self.stub.CancelJob(self.pb.CancelJobRequest(job_id=job_id), metadata=self.meta(owner), timeout=30)
                self.count("cancels")
            except self.grpc.RpcError as e:
                if e.code() != self.grpc.StatusCode.FAILED_PRECONDITION:  # it had ended
                    raise

    def list(self):
        for owner in TOKENS:
            request = self.pb.ListJobsRequest(page_size=20)
            while True:
                page = self.stub.ListJobs(request, metadata=self.meta(owner), timeout=30)
                if not page.next_page_token:
                    break
                request.page_token = page.next_page_token
        for job_id, owner in self.recent(3):
            self.job(job_id, owner)
        self.count("lists")

    def download(self):
        done = [(i, o) for i, o in self.recent(40) if self.job(i, o).state == self.ev.SUCCEEDED]
        if not done:
            return
        job_id, owner = random.choice(done)
        digest = hashlib.sha256()
        for chunk in self.stub.DownloadResult(self.pb.DownloadResultRequest(job_id=job_id),
                                              metadata=self.meta(owner), timeout=120):
            digest.update(chunk.data)
        stored = self.job(job_id, owner).result_sha256
        if digest.hexdigest() != stored:
            self.problem(f"download of {job_id}: SHA-256 {digest.hexdigest()} but the store has {stored}")
        self.count("downloads")

    def http(self, method, path, cookie="", body=None, stream=False):
        connection = http.client.HTTPConnection("127.0.0.1", self.web_port, timeout=600 if stream else 30)
        headers = {"Cookie": cookie} if cookie else {}
        if body is not None:
            headers["Content-Type"] = "application/x-www-form-urlencoded"
            headers["Origin"] = f"http://127.0.0.1:{self.web_port}"
        connection.request(method, path, body=body, headers=headers)
        response = connection.getresponse()
        data = response.read()
        connection.close()
        self.count("pages")
        return response, data

    def login(self, owner):
        response, _ = self.http("POST", "/api/login", body=urllib.parse.urlencode({"token": TOKENS[owner]}))
        if response.status != 303:
            raise ValueError(f"login {response.status}")
        return response.getheader("Set-Cookie").split(";", 1)[0]

    def sse(self):
        for job_id, owner in random.sample(self.recent(), min(1, len(self.recent()))):
            cookie = self.login(owner)
            response, data = self.http("GET", f"/api/jobs/{job_id}/events", cookie, stream=True)
            ids = [int(line[3:]) for line in data.decode().splitlines() if line.startswith("id:")]
            if response.status not in (200, 204) or ids != list(range(1, len(ids) + 1)):
                self.problem(f"event stream of {job_id}: {response.status}, ids {ids[:5]}...")
            self.count("sse")

    def dashboard(self):
        owner = random.choice(list(TOKENS))
        cookie = self.login(owner)
        for path in ["/", "/beds", "/studies", "/api/me", "/api/jobs", "/api/beds", "/api/studies"]:
            response, _ = self.http("GET", path, cookie)
            if response.status != 200:
                raise ValueError(f"{path}: {response.status}")
        for job_id, job_owner in self.recent(3):
            if job_owner == owner:
                self.http("GET", f"/jobs/{job_id}", cookie)
                self.http("GET", f"/api/jobs/{job_id}/files/summary.json", cookie)
        self.http("POST", "/api/logout", cookie, body="")

    def prepare_bed(self, timeout=1800):
        """The bed every job of the soak loads, prepared before the traffic starts."""
        job = self.stub.PrepareBed(self.pb.PrepareBedRequest(spec_json=self.specs["noop"]),
                                   metadata=self.meta("alice"), timeout=30)
        give_up = time.monotonic() + timeout
        while self.ev.JobState.Name(self.job(job.id, "alice").state) not in TERMINAL:
            if time.monotonic() > give_up:
                raise SystemExit("the bed was not prepared in time")
            time.sleep(2)
        print(f"bed prepared ({self.ev.JobState.Name(self.job(job.id, 'alice').state)})", flush=True)

    def drain(self, timeout=900):
        """Waits until every accepted job ended; returns the ones that did not."""
        give_up = time.monotonic() + timeout
        while True:
            open_jobs = [i for i, o in list(self.jobs.items())
                         if self.ev.JobState.Name(self.job(i, o).state) not in TERMINAL]
            if not open_jobs or time.monotonic() > give_up:
                return open_jobs
            time.sleep(2)


def plot(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    minutes = [r["elapsed_s"] / 60 for r in rows]
    fig, axes = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    for ax, key, label in zip(axes, ["rss_kb", "threads", "fds"],
                              ["resident memory (MB)", "threads", "open file descriptors"]):
        values = [r[key] / 1024 if key == "rss_kb" else r[key] for r in rows]
        ax.plot(minutes, values, marker="o", ms=3)
        ax.set_ylabel(label)
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("minutes of mixed traffic")
    axes[0].set_title(f"craterd under a soak: {rows[-1]['submitted']} jobs, {rows[-1]['watches']} watches, "
                      f"{rows[-1]['pages']} HTTP requests", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--minutes", type=float, default=30)
    parser.add_argument("--sample-seconds", type=float, default=60)
    parser.add_argument("--build", type=pathlib.Path, default=ROOT / "build")
    parser.add_argument("--out", type=pathlib.Path, default=ROOT / "out" / "soak")
    parser.add_argument("--rss-growth-mb", type=float, default=32)
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    os.environ.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    os.environ.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    daemon, grpc_port, web_port = start_daemon(args.build.resolve(), args.out.resolve())
    soak = Soak(grpc_port, web_port, args.minutes)
    soak.prepare_bed()
    soak.until = time.monotonic() + 60 * args.minutes
    workers = [(2.0, soak.submit)] + [(1.0, soak.watch)] * 3 + [(1.0, soak.sse)] * 2 + [
        (15.0, soak.cancel), (1.0, soak.list), (3.0, soak.download), (5.0, soak.dashboard)]
    threads = [threading.Thread(target=soak.loop, args=w, daemon=True) for w in workers]
    for t in threads:
        t.start()
    rows, started = [], time.monotonic()
    fields = ["elapsed_s", "rss_kb", "threads", "fds", *soak.counts]
    with open(args.out / "soak.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fields)
        writer.writeheader()
        while True:
            rss, n_threads, fds = process_sample(daemon.pid)
            with soak.lock:
                row = {"elapsed_s": round(time.monotonic() - started, 1), "rss_kb": rss, "threads": n_threads,
                       "fds": fds, **soak.counts}
            rows.append(row)
            writer.writerow(row)
            f.flush()
            print(" ".join(f"{k}={v}" for k, v in row.items()), flush=True)
            if not soak.running():
                break
            time.sleep(min(args.sample_seconds, max(0.0, soak.until - time.monotonic())))
    for t in threads:
        t.join(timeout=660)
    left = soak.drain()
    plot(rows, args.out / "soak.png")
    daemon.terminate()
    daemon.wait(timeout=60)
    third = max(1, len(rows) // 3)
    middle, last = rows[third:2 * third] or rows, rows[-third:]
    growth = {k: max(r[k] for r in last) - max(r[k] for r in middle) for k in ["rss_kb", "threads", "fds"]}
    verdicts = [
        (not left, f"every accepted job ended ({len(soak.jobs)} accepted; not ended: {left[:5]})"),
        (soak.counts["errors"] == 0, f"no request failed ({soak.counts['errors']}: {soak.problems[:3]})"),
        (growth["rss_kb"] < args.rss_growth_mb * 1024,
         f"RSS bounded: the last third's peak {growth['rss_kb'] / 1024:+.1f} MB on the middle third's"),
        (growth["threads"] <= 20, f"threads bounded: {growth['threads']:+d}"),
        (growth["fds"] <= 20, f"file descriptors bounded: {growth['fds']:+d}"),
        (daemon.returncode == 0, f"craterd shut down cleanly (exit {daemon.returncode})"),
    ]
    for ok, text in verdicts:
        print("ok:" if ok else "FAILED:", text)
    print(f"samples in {args.out / 'soak.csv'}, plot {args.out / 'soak.png'}")
    return 0 if all(ok for ok, _ in verdicts) else 1


if __name__ == "__main__":
    sys.exit(main())
