"""Every executable behaves on its command line (issue 33): --help, -h and --version exit 0 at
once with something on stdout and do no work (run in an empty directory, which stays empty;
crater-bench used to start a benchmark), an unknown option exits 2 naming it with the usage
line, the version is the project's (CMake's) in every binary and in the Python package, `crater`
has per-command help, and deploy/crater-completion.bash parses and completes every command.
craterd --check-config refuses the example config's placeholder tokens and an unwritable
data_dir and passes a usable config; the example's data_dir is the shipped unit's writable
directory; the dashboard port answers /healthz."""
import os
import pathlib
import re
import subprocess
import sys
import tempfile
import time

import json
import urllib.request

from crater_test_support import CraterTestCase, run_tests, start_daemon, stop_daemon

PROGRAMS = ["solver/crater-solve", "solver/crater-bench", "solver/crater-insert",
            "solver/crater-stability-map", "solver/crater-study-pack", "server/craterd",
            "client/crater"]


class ExecutablesHelpTest(CraterTestCase):
    def project_version(self):
        text = (pathlib.Path(self.source_dir) / "CMakeLists.txt").read_text()
        return re.search(r"project\(crater VERSION ([0-9.]+)", text).group(1)

    def run_in(self, work, *words):
        start = time.monotonic()
        run = subprocess.run(list(words), capture_output=True, text=True, cwd=work, timeout=60,
                             env=dict(os.environ, HOME=str(work)))
        return run, time.monotonic() - start

    def test_every_executable(self):
        version = self.project_version()
        for name in PROGRAMS:
            program = str(pathlib.Path(self.binary_dir) / name)
            with tempfile.TemporaryDirectory() as tmp:
                for flag in ("--help", "-h", "--version"):
                    run, seconds = self.run_in(tmp, program, flag)
                    self.expect(run.returncode == 0 and run.stdout.strip() and seconds < 5,
                                f"{name} {flag}: exit {run.returncode}, {len(run.stdout)} chars, "
                                f"{seconds:.2f} s")
                    if flag == "--help":
                        self.expect("usage:" in run.stdout and "exit codes" in run.stdout,
                                    f"{name} --help shows the usage and the exit codes")
                    if flag == "--version":
                        self.expect(run.stdout.split() == [pathlib.Path(name).name, version],
                                    f"{name} --version is the project's {version}: {run.stdout.strip()}")
                run, _ = self.run_in(tmp, program, "--no-such-flag")
                self.expect(run.returncode == 2 and "--no-such-flag" in run.stderr and "usage:" in run.stderr,
                            f"{name} --no-such-flag exits 2 naming it: {run.returncode} {run.stderr[:120]!r}")
                self.expect(os.listdir(tmp) == [], f"{name}: help, version and a bad flag leave no files")

    def test_crater_commands(self):
        cli = str(pathlib.Path(self.binary_dir) / "client" / "crater")
        with tempfile.TemporaryDirectory() as tmp:
            run, _ = self.run_in(tmp, cli, "submit", "--help")
            self.expect(run.returncode == 0 and run.stdout.startswith("usage: crater submit SPEC.json"),
                        f"crater submit --help: {run.stdout.strip()}")
            run, _ = self.run_in(tmp, cli, "study", "table", "-h")
            self.expect(run.returncode == 0 and "--points" in run.stdout, "crater study table -h")
            run, _ = self.run_in(tmp, cli, "study")
            self.expect(run.returncode == 2 and "crater study submit" in run.stderr,
                        "crater study alone prints the study commands (exit 2)")
            run, _ = self.run_in(tmp, cli, "list", "--jsno")
            self.expect(run.returncode == 2 and "--jsno" in run.stderr and "usage: crater list" in run.stderr,
                        f"an unknown option of a command is an error: {run.stderr.strip()}")
            run, _ = self.run_in(tmp, cli, "get")
            self.expect(run.returncode == 2 and "missing JOB" in run.stderr, f"a missing argument: {run.stderr.strip()}")
            run, _ = self.run_in(tmp, cli, "cancel", "a", "b")
            self.expect(run.returncode == 2 and "unexpected argument b" in run.stderr, "an extra argument")

    def test_python_version(self):
        sys.path.insert(0, str(pathlib.Path(self.source_dir) / "client" / "python"))
        import crater_client
        self.expect(crater_client.__version__ == self.project_version(),
                    f"crater_client.__version__ is the project's: {crater_client.__version__}")
        from setuptools.config.pyprojecttoml import read_configuration
        package = pathlib.Path(self.source_dir) / "client" / "python"
        cwd = os.getcwd()
        try:
            os.chdir(package)  # the dynamic version's file is relative to the project
            packaged = read_configuration("pyproject.toml")["project"]["version"]
        finally:
            os.chdir(cwd)
        self.expect(packaged == self.project_version(), f"pip installs it as version {packaged}")

    def test_bash_completion(self):
        script = pathlib.Path(self.source_dir) / "deploy" / "crater-completion.bash"
        run = subprocess.run(["bash", "-n", str(script)], capture_output=True, text=True)
        self.expect(run.returncode == 0, f"bash -n parses the completion script: {run.stderr}")
        cli = str(pathlib.Path(self.binary_dir) / "client" / "crater")
        helps = subprocess.run([cli, "--help"], capture_output=True, text=True).stdout
        helps += subprocess.run([cli, "study", "--help"], capture_output=True, text=True).stdout
        commands = re.findall(r"^  crater ((?:study )?[a-z-]+)", helps, re.M)
        self.assertGreater(len(commands), 10)

        def complete(*words):
            line = " ".join(words)
            probe = (f"source {script}; COMP_WORDS=({line}); COMP_CWORD={len(words) - 1}; "
                     "_crater; printf '%s\\n' \"${COMPREPLY[@]}\"")
            return subprocess.run(["bash", "-c", probe], capture_output=True, text=True).stdout.split()

        top = complete("crater", "''")
        studies = complete("crater", "study", "''")
        for command in commands:
            words = command.split()
            found = studies if words[0] == "study" and len(words) > 1 else top
            self.expect(words[-1] in found, f"completion offers {command}")
        self.expect(complete("crater", "pr") == ["prepare-bed"], "crater pr<TAB> completes prepare-bed")
        self.expect("--json" in complete("crater", "list", "--"), "crater list --<TAB> offers --json")

    def test_check_config(self):
        craterd = str(pathlib.Path(self.binary_dir) / "server" / "craterd")
        deploy = pathlib.Path(self.source_dir) / "deploy"
        example = (deploy / "craterd.example.conf").read_text()
        run = subprocess.run([craterd, "--config", str(deploy / "craterd.example.conf"), "--check-config"],
                             capture_output=True, text=True, timeout=30)
        self.expect(run.returncode == 1 and "users[0].token: is a placeholder" in run.stderr,
                    f"the example's placeholder tokens are refused: {run.stderr.strip()}")
        unit = (deploy / "craterd.service").read_text()
        writable = re.search(r"^ReadWritePaths=(\S+)", unit, re.M).group(1)
        state = "/var/lib/" + re.search(r"^StateDirectory=(\S+)", unit, re.M).group(1)
        data_dir = re.search(r'^data_dir: "([^"]+)"', example, re.M).group(1)
        self.expect(data_dir == writable == state,
                    f"the example's data_dir {data_dir} is the unit's writable state directory {writable}")
        settings = [line.split("#")[0] for line in example.splitlines()]
        relative = [s for s in settings if re.search(r'_(dir|path|file)\w*: "(?!/)', s)]
        self.expect(relative == [], f"no path of the example depends on where it is installed: {relative}")
        with tempfile.TemporaryDirectory() as tmp:
            usable = example.replace(f'data_dir: "{data_dir}"', f'data_dir: "{tmp}/data"')
            usable = re.sub(r'token: "change-me-(\w+)-token"', r'token: "\1-0123456789abcdef"', usable)
            config = pathlib.Path(tmp) / "craterd.conf"
            config.write_text(usable)
            run = subprocess.run([craterd, "--config", str(config), "--check-config"], capture_output=True,
                                 text=True, timeout=30)
            self.expect(run.returncode == 0 and "is usable" in run.stdout and not (pathlib.Path(tmp) / "data" / "jobs.sqlite").exists(),
                        f"the example with real tokens passes, creating no job store: {run.stdout.strip()} {run.stderr.strip()}")
            config.write_text(usable.replace(f'data_dir: "{tmp}/data"', 'data_dir: "/proc/crater-data"'))
            run = subprocess.run([craterd, "--config", str(config), "--check-config"], capture_output=True,
                                 text=True, timeout=30)
            self.expect(run.returncode == 1 and "data_dir: /proc/crater-data is not a directory craterd can write" in run.stderr,
                        f"an unwritable data_dir is named: {run.stderr.strip()}")

    def test_healthz(self):
        with tempfile.TemporaryDirectory() as tmp:
            daemon, _ = start_daemon(self.binary_dir, tmp, ['dashboard { listen_address: "127.0.0.1:0" }'])
            try:
                line = daemon.stdout.readline()
                port = int(re.search(r"dashboard on port (\d+)", line).group(1))
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/healthz", timeout=10) as answer:
                    body = json.loads(answer.read())
                    self.expect(answer.status == 200 and body["status"] == "ok" and body["version"] == self.project_version(),
                                f"/healthz answers without a login: {body}")
            finally:
                stop_daemon(daemon)


if __name__ == "__main__":
    run_tests()
