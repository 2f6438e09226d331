"""The craterd the benchmarks start (watchers.py, dashboard_watchers.py): a config on loopback
ports with one user, one rank per job and one job at a time, and the daemon started on it,
its ports read from what it prints when it listens."""
import pathlib
import subprocess

TOKEN = "bench-token-0123456789"


def write_config(out: pathlib.Path, solver: pathlib.Path, extra=()) -> pathlib.Path:
    """out/craterd.conf for a daemon keeping its data in out/data; `extra`: more config lines."""
    config = out / "craterd.conf"
    config.write_text("\n".join([
        'listen_address: "127.0.0.1:0"',
        f'data_dir: "{out / "data"}"',
        f'solver_path: "{solver}"',
        "ranks_per_job: 1",
        "max_concurrent_jobs: 1",
        f'users {{ name: "bench" token: "{TOKEN}" }}',
        *extra,
    ]) + "\n")
    return config


def start(craterd: pathlib.Path, config: pathlib.Path, log: pathlib.Path, dashboard=False):
    """The daemon's process and its gRPC port, and its dashboard's port with `dashboard`; its
    stderr goes to `log`."""
    daemon = subprocess.Popen([str(craterd), "--config", str(config)], stdout=subprocess.PIPE,
                              stderr=open(log, "w"), text=True)
    grpc_port = None
    for line in daemon.stdout:
        if "listening on port" in line:
            grpc_port = int(line.rsplit(" ", 1)[1])
            if not dashboard:
                return daemon, grpc_port
        elif dashboard and "dashboard" in line and grpc_port:
            return daemon, grpc_port, int(line.rsplit(" ", 1)[1])
    raise SystemExit(f"craterd did not start: see {log}")
