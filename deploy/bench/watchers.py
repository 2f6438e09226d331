#!/usr/bin/python3
"""What many WatchJob watchers cost craterd in threads and memory (issue 31). Starts a craterd
(--craterd) on loopback, submits one impact (--scene), and once it runs attaches --watchers
WatchJob streams to it from this one process (grpc.aio: one thread, over --channels
connections). It samples the daemon's /proc/PID/status (Threads, VmRSS, VmHWM) with the job
running and no watcher, then every second for --seconds with every watcher attached, and again
after the job was cancelled and the watchers ended; it checks that every watcher got every event
once, in order, and prints the figures and the daemon's threads by name at their most. With
--freeze the solver is stopped (SIGSTOP) from before the first sample with the job running to
the cancel, so the watchers get heartbeats only and the memory is what the open streams hold,
not what the events in flight do. A
benchmark, run on demand: nothing here fails on its numbers (threads and memory, unlike times,
do not depend on what else the machine runs).

--craterd picks the daemon to measure, so that two builds can be compared on the same solver
(--build's crater-solve) and the same job: e.g. a copy of main's craterd against this branch's.

usage: deploy/bench/watchers.py [--watchers 1000] [--channels 10] [--seconds 20] [--freeze]
                                [--craterd build/server/craterd] [--build build]
                                [--scene deploy/scenes/tiny.json] [--out out/bench_watchers]
"""
import argparse
import asyncio
import collections
import json
import os
import pathlib
import shutil
import signal
import statistics
import sys
import time

import bench_daemon
from bench_daemon import TOKEN

ROOT = pathlib.Path(__file__).resolve().parents[2]
METADATA = (("authorization", f"Bearer {TOKEN}"),)
TERMINAL = {"SUCCEEDED", "FAILED", "CANCELLED"}


def sample(pid):
    """Threads, VmRSS and VmHWM (kB) of a process, from /proc/PID/status."""
    status = dict(line.split(":", 1) for line in pathlib.Path(f"/proc/{pid}/status").read_text().splitlines())
    return {"threads": int(status["Threads"]), "rss_kb": int(status["VmRSS"].split()[0]),
            "hwm_kb": int(status["VmHWM"].split()[0])}


def threads_by_name(pid):
    """How many of the process's threads have each name (/proc/PID/task/*/comm)."""
    names = collections.Counter()
    for task in pathlib.Path(f"/proc/{pid}/task").iterdir():
        try:
            names[(task / "comm").read_text().strip()] += 1
        except OSError:
            pass  # a thread that ended meanwhile
    return dict(names.most_common())


def signal_solver(job_dir, signum):
    """Sends signum to every process whose command line names the job's directory (the solver,
    and mpirun's ranks if any); returns how many."""
    count = 0
    for proc in pathlib.Path("/proc").iterdir():
        try:
            if proc.name.isdigit() and str(job_dir) in (proc / "cmdline").read_bytes().decode(errors="replace"):
                os.kill(int(proc.name), signum)
                count += 1
        except (OSError, ProcessLookupError):
            pass  # gone meanwhile
    return count


class Watcher:
    """One WatchJob stream from the start of the log to its end."""

    def __init__(self, stub, pb, job_id):
        self.stub, self.pb, self.job_id = stub, pb, job_id
        self.seqs, self.heartbeats, self.code, self.details = [], 0, None, ""
        self.first = asyncio.get_running_loop().create_future()

    async def run(self):
        call = self.stub.WatchJob(self.pb.WatchJobRequest(job_id=self.job_id), metadata=METADATA)
        try:
            async for response in call:
                if response.HasField("event"):
                    self.seqs.append(response.event.seq)
                else:
                    self.heartbeats += 1
                if not self.first.done():
                    self.first.set_result(True)
        except Exception:  # the call's status says what happened
            pass
        self.code, self.details = (await call.code()).name, await call.details()
        if not self.first.done():
            self.first.set_result(False)


async def job_state(stub, pb, events_pb, job_id):
    job = await stub.GetJob(pb.GetJobRequest(job_id=job_id), metadata=METADATA, timeout=60)
    return events_pb.JobState.Name(job.state), job.last_seq


async def sample_for(pid, seconds):
    samples, most_threads, names = [], 0, {}
    for _ in range(max(1, int(seconds))):
        await asyncio.sleep(1)
        samples.append(sample(pid))
        if samples[-1]["threads"] > most_threads:
            most_threads, names = samples[-1]["threads"], threads_by_name(pid)
    return samples, names


async def measure(args, pid, port):
    import grpc
    from crater.v1 import events_pb2, service_pb2, service_pb2_grpc
    channels = [grpc.aio.insecure_channel(f"127.0.0.1:{port}") for _ in range(args.channels)]
    stubs = [service_pb2_grpc.ImpactServiceStub(c) for c in channels]
    stub = stubs[0]
    figures = {"idle": sample(pid)}
    spec = pathlib.Path(args.scene).read_text()
    job = await stub.SubmitImpact(service_pb2.SubmitImpactRequest(spec_json=spec), metadata=METADATA, timeout=60)
    while (await job_state(stub, service_pb2, events_pb2, job.id))[0] == "QUEUED":
        await asyncio.sleep(0.5)
    await asyncio.sleep(2)  # the solver under way
    job_dir = pathlib.Path(args.out).resolve() / "data" / "jobs" / job.id
    frozen = args.freeze and signal_solver(job_dir, signal.SIGSTOP) > 0
    figures["running, no watcher"] = sample(pid)

    started = time.monotonic()
    watchers = [Watcher(stubs[i % len(stubs)], service_pb2, job.id) for i in range(args.watchers)]
    tasks = [asyncio.create_task(w.run()) for w in watchers]
    await asyncio.gather(*(w.first for w in watchers))
    attach_s = time.monotonic() - started
    samples, names = await sample_for(pid, args.seconds)
    sampled_state, _ = await job_state(stub, service_pb2, events_pb2, job.id)
    still_open = sum(1 for t in tasks if not t.done())
    figures[f"{args.watchers} watchers"] = {
        "threads": max(s["threads"] for s in samples),
        "threads_median": statistics.median(s["threads"] for s in samples),
        "rss_kb": max(s["rss_kb"] for s in samples), "hwm_kb": samples[-1]["hwm_kb"]}

    if frozen:
        signal_solver(job_dir, signal.SIGCONT)
    if sampled_state not in TERMINAL:
        await stub.CancelJob(service_pb2.CancelJobRequest(job_id=job.id), metadata=METADATA, timeout=60)
    await asyncio.gather(*tasks)
    await asyncio.sleep(2)
    figures["after"] = sample(pid)
    state, last_seq = await job_state(stub, service_pb2, events_pb2, job.id)
    complete = sum(1 for w in watchers if w.code == "OK" and w.seqs == list(range(1, last_seq + 1)))
    codes = collections.Counter(f"{w.code} {w.details}".strip() for w in watchers)
    for c in channels:
        await c.close()
    return {"job": job.id, "job_state": state, "events": last_seq, "attach_s": attach_s,
            "frozen": frozen, "state_after_sampling": sampled_state, "open_after_sampling": still_open,
            "complete_watchers": complete, "codes": dict(codes),
            "heartbeats": sum(w.heartbeats for w in watchers), "figures": figures,
            "threads_by_name_at_most": names, "samples": samples}


def report(args, result):
    print(f"\ncraterd: {args.craterd}")
    print(f"job {result['job']}: {result['job_state']}, {result['events']} events; {args.watchers} watchers over "
          f"{args.channels} connection(s) attached in {result['attach_s']:.1f} s")
    print(f"after {args.seconds:g} s of sampling the job was {result['state_after_sampling']}"
          f"{' (its solver stopped)' if result['frozen'] else ''} and "
          f"{result['open_after_sampling']} watchers were open")
    print(f"{'':>22} {'threads':>8} {'VmRSS MB':>9} {'VmHWM MB':>9}")
    for name, f in result["figures"].items():
        print(f"{name:>22} {f['threads']:>8} {f['rss_kb'] / 1024:>9.1f} {f['hwm_kb'] / 1024:>9.1f}")
    print("threads by name at their most:",
          ", ".join(f"{n} {c}" for n, c in result["threads_by_name_at_most"].items()))
    print(f"watchers with every event once, in order, and OK: {result['complete_watchers']} of {args.watchers}; "
          f"ends: {result['codes']}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--watchers", type=int, default=1000)
    parser.add_argument("--channels", type=int, default=10, help="connections the watchers share")
    parser.add_argument("--seconds", type=float, default=20, help="sampling with the watchers attached")
    parser.add_argument("--freeze", action="store_true",
                        help="stop the solver while sampling: heartbeats only, no events")
    parser.add_argument("--craterd", default=str(ROOT / "build" / "server" / "craterd"))
    parser.add_argument("--build", default=str(ROOT / "build"), help="where crater-solve and the Python stubs are")
    parser.add_argument("--scene", default=str(ROOT / "deploy" / "scenes" / "tiny.json"))
    parser.add_argument("--out", default=str(ROOT / "out" / "bench_watchers"))
    args = parser.parse_args()
    build, out = pathlib.Path(args.build).resolve(), pathlib.Path(args.out).resolve()
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    sys.path.insert(0, str(ROOT / "client" / "python"))
    import crater_client._stubs  # noqa: F401  (puts the generated crater.v1 modules on the path)

    config = bench_daemon.write_config(out, build / "solver" / "crater-solve")
    daemon, port = bench_daemon.start(pathlib.Path(args.craterd).resolve(), config, out / "craterd.log")
    try:
        result = asyncio.run(measure(args, daemon.pid, port))
    finally:
        daemon.terminate()
        daemon.wait(timeout=120)
    result["craterd"], result["watchers"], result["channels"] = args.craterd, args.watchers, args.channels
    report(args, result)
    (out / "watchers.json").write_text(json.dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    main()
