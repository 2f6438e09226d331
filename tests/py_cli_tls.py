"""The crater CLI over TLS (issue 12): with --ca it submits to and lists a TLS craterd;
without it (a plaintext channel, or TLS without the CA) it cannot and exits 7 "unreachable";
`watch` of a job whose server is killed mid-watch backs off and exits 7 (it used to exit 0)."""
import json
import os
import pathlib
import signal
import subprocess
import tempfile

from crater_test_support import CraterTestCase, TOKENS, run_tests, start_daemon, stop_daemon
from py_service_tls import self_signed_certificate


def kill_solvers(work):
    """The solver of the job outlives a SIGKILLed daemon (its own process group): end it."""
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            cmdline = pathlib.Path(f"/proc/{pid}/cmdline").read_bytes()
        except OSError:
            continue
        if str(work).encode() in cmdline and b"crater-solve" in cmdline:
            os.kill(int(pid), signal.SIGKILL)


class CliTlsTest(CraterTestCase):
    def test_cli_tls(self):
        cli = str(pathlib.Path(self.binary_dir) / "client" / "crater")
        with tempfile.TemporaryDirectory() as tmp:
            work = pathlib.Path(tmp)
            key, cert = self_signed_certificate(work)
            daemon, port = start_daemon(self.binary_dir, work, [f'tls {{ cert_file: "{cert}" key_file: "{key}" }}'])

            def crater(*words):
                return subprocess.run([cli, "--token", TOKENS["alice"], *words], capture_output=True, text=True,
                                      timeout=120)

            try:
                listed = crater("--server", f"localhost:{port}", "--ca", str(cert), "list")
                self.expect(listed.returncode == 0, f"crater --ca lists jobs over TLS (exit {listed.returncode}: {listed.stderr})")
                beds = crater("--server", f"localhost:{port}", "--tls", "--ca", str(cert), "beds")
                self.expect(beds.returncode == 0, f"--tls --ca lists beds (exit {beds.returncode}: {beds.stderr})")
                plain = crater("--server", f"127.0.0.1:{port}", "list")
                self.expect(plain.returncode == 7, f"a plaintext CLI cannot talk to a TLS server: exit {plain.returncode}")
                untrusted = crater("--server", f"localhost:{port}", "--tls", "list")
                self.expect(untrusted.returncode == 7, f"--tls without the CA (system roots) is refused: exit {untrusted.returncode}")
                spec = json.loads((pathlib.Path(self.source_dir) / "deploy" / "scenes" / "tiny.json").read_text())
                spec_path = work / "tiny.json"
                spec_path.write_text(json.dumps(spec))
                submitted = crater("--server", f"localhost:{port}", "--ca", str(cert), "submit", str(spec_path))
                self.expect(submitted.returncode == 0, f"submit over TLS: {submitted.stderr}")
                job_id = submitted.stdout.split()[0]
                watcher = subprocess.Popen([cli, "--token", TOKENS["alice"], "--server", f"localhost:{port}", "--ca",
                                            str(cert), "watch", job_id], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                           text=True)
                self.expect(watcher.stdout.readline().startswith("[1] QUEUED"), "watch over TLS shows the job's events")
                daemon.kill()  # SIGKILL: the stream breaks, nothing answers any more
                daemon.wait()
                _, err = watcher.communicate(timeout=120)
                self.expect(watcher.returncode == 7 and "unreachable" in err,
                            f"watch exits 7 when the server stays gone: {watcher.returncode} {err.strip()}")
            finally:
                if daemon.poll() is None:
                    stop_daemon(daemon)
                kill_solvers(work)


if __name__ == "__main__":
    run_tests()
