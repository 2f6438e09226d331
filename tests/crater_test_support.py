"""Shared pieces of the Python tests: a unittest base class with the CTest entry point
(--source-dir and --binary-dir, as tests/CMakeLists.txt passes them) and soft checks, and a real
craterd (a config in a temporary directory, loopback port 0, two users, started as its own
process; the port is read from its first line)."""
import argparse
import pathlib
import subprocess
import sys
import unittest

TOKENS = {"alice": "alice-token-0123456789", "bob": "bob-token-0123456789"}


class CraterTestCase(unittest.TestCase):
    """A test of the checkout in source_dir built in binary_dir (both strings, set by
    run_tests). The scenario tests run one long story (a daemon, a job, its results), so their
    checks are soft: expect() reports a failed check as a failed subtest and the story goes on,
    so one failure does not hide the ones after it. A step later steps need uses a plain
    self.assert*() instead, which ends the test."""
    source_dir = None
    binary_dir = None

    def expect(self, condition, message):
        with self.subTest(message):
            if not condition:
                self.fail(message)
            print("ok:", message, flush=True)


def run_tests():
    """The CTest entry point: parses --source-dir and --binary-dir, runs the module's tests
    with unittest (further arguments go to unittest, e.g. a test name), exits 1 if any failed."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--source-dir", required=True)
    parser.add_argument("--binary-dir", required=True)
    args, rest = parser.parse_known_args()
    CraterTestCase.source_dir = args.source_dir
    CraterTestCase.binary_dir = args.binary_dir
    unittest.main(module="__main__", argv=[sys.argv[0], *rest], verbosity=2)


def start_daemon(binary_dir, work, extra_config=(), solver_path=None):
    """Returns (process, port). extra_config: more lines of the daemon's config; solver_path:
    another solver than the build's crater-solve."""
    config = pathlib.Path(work) / "craterd.conf"
    config.write_text("\n".join([
        'listen_address: "127.0.0.1:0"',
        'data_dir: "data"',
        f'solver_path: "{solver_path or pathlib.Path(binary_dir) / "solver" / "crater-solve"}"',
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
    daemon.stdout.close()
    daemon.stderr.close()
    if daemon.returncode != 0:
        raise AssertionError(f"craterd did not shut down cleanly on SIGTERM: exit {daemon.returncode}")
    print("ok: craterd shut down cleanly on SIGTERM", flush=True)
