"""Shared pieces of the Python tests: the checks and the CTest entry point (arguments, the
closing "N passed, N failed" line, the exit code), and a real craterd (a config in a temporary
directory, loopback port 0, two users, started as its own process; the port is read from its
first line)."""
import argparse
import pathlib
import subprocess
import sys

TOKENS = {"alice": "alice-token-0123456789", "bob": "bob-token-0123456789"}


def check(condition, message):
    if not condition:
        raise AssertionError(message)
    print("ok:", message)


def run_test(body):
    """Runs body(args) with --source-dir and --binary-dir parsed, as CTest calls the scripts."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--source-dir", required=True)
    parser.add_argument("--binary-dir", required=True)
    args = parser.parse_args()
    try:
        body(args)
    except AssertionError as e:
        print("FAILED:", e)
        print("0 passed, 1 failed")
        sys.exit(1)
    print("1 passed, 0 failed")


def start_daemon(binary_dir, work, extra_config=()):
    """Returns (process, port). extra_config: more lines of the daemon's config."""
    config = pathlib.Path(work) / "craterd.conf"
    config.write_text("\n".join([
        'listen_address: "127.0.0.1:0"',
        'data_dir: "data"',
        f'solver_path: "{pathlib.Path(binary_dir) / "solver" / "crater-solve"}"',
        "ranks_per_job: 1",
        "max_concurrent_jobs: 1",
        "heartbeat_seconds: 1",
        *[f'users {{ name: "{name}" token: "{token}" }}' for name, token in TOKENS.items()],
        *extra_config,
    ]) + "\n")
    daemon = subprocess.Popen([str(pathlib.Path(binary_dir) / "server" / "craterd"), "--config", str(config)],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    for line in daemon.stdout:
        if "listening on port" in line:
            return daemon, int(line.rsplit(" ", 1)[1])
    raise AssertionError(f"craterd did not start: {daemon.stderr.read()}")


def stop_daemon(daemon):
    daemon.terminate()
    daemon.wait(timeout=60)
    check(daemon.returncode == 0, "craterd shut down cleanly on SIGTERM")
