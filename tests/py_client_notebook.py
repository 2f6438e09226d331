"""The Python client as a notebook uses it (issue 12), against a real craterd: importing the
plots keeps the caller's matplotlib backend, plot functions draw into given axes and return the
Figure (a_y in units of the spec's own gravity), wait(timeout) gives up while the job is still
queued (heartbeats only), summary() is the typed message, result() works with Debian's
protobuf, and watch(progress=True) draws a tqdm bar. The plot functions take paths too and all
return Figures, no module of the package chooses a backend, and Client() finds its server and
token as the CLI does (issue 33)."""
import contextlib
import io
import json
import os
import pathlib
import sys
import tempfile

import matplotlib

matplotlib.use("svg")  # a backend of the caller's choosing, as Jupyter's inline one would be
import h5py  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from crater_test_support import CraterTestCase, TOKENS, run_tests, start_daemon, stop_daemon# noqa: E402


class ClientNotebookTest(CraterTestCase):
    def test_no_backend_choice_in_the_library(self):
        package = pathlib.Path(self.source_dir) / "client" / "python" / "crater_client"
        choosing = [p.name for p in package.glob("*.py") if "matplotlib.use(" in p.read_text()
                    or "switch_backend(" in p.read_text()]
        self.expect(choosing == [], f"no module of crater_client chooses a matplotlib backend: {choosing}")

    def check_phase_bars(self, drawn, job_id, events):
        """One tqdm bar per solver phase, each going up only, and the ETAs from the stop rule:
        the impact's fraction is of its expected end, not of stop.max_time."""
        import re
        phases = []
        for e in events:
            if e.kind == "progress" and (not phases or phases[-1] != e.data["phase"]):
                phases.append(e.data["phase"])
        bars = {}
        for piece in re.split(r"[\r\n]+", drawn):
            m = re.match(rf"job {job_id} (\w+):\s*\d+%.*\| (\d+)/100 %", piece.strip())
            if m:
                bars.setdefault(m.group(1), []).append(int(m.group(2)))
        self.expect(list(bars) == phases, f"a bar for each phase in order: {list(bars)} (events: {phases})")
        self.expect(all(values == sorted(values) for values in bars.values()),
                    f"no bar runs backwards: {({k: v[:3] + v[-3:] for k, v in bars.items()})}")
        self.expect(bars.get("settle", [0])[-1] == 100 and bars.get("impact", [0])[-1] == 100,
                    "the settling and the impact bars end at 100 %")
        impact = [e.data for e in events if e.kind == "progress" and e.data["phase"] == "impact"]
        known = [p for p in impact if p["fraction_done"] >= 0]
        self.expect(len(known) >= 2 and all(p["fraction_done"] <= 0.99 for p in known)
                    and any(p["fraction_done"] > p["simulated_time_s"] / 0.03 + 0.05 for p in known),
                    "the impact's fraction is of its expected end (ahead of time / max_time): "
                    f"{[(round(p['simulated_time_s'], 4), round(p['fraction_done'], 3)) for p in known[:6]]}")

    def check_configuration(self, port, job_id, work):
        """Client() finds the server and token as the CLI does: arguments, then CRATER_SERVER and
        CRATER_TOKEN, then the config file (CRATER_CONFIG or ~/.config/crater/client.json)."""
        from crater_client import Client
        saved = {k: os.environ.get(k) for k in ("CRATER_SERVER", "CRATER_TOKEN", "CRATER_CONFIG", "HOME")}
        try:
            home = work / "home"
            (home / ".config" / "crater").mkdir(parents=True)
            (home / ".config" / "crater" / "client.json").write_text(
                json.dumps({"server": f"127.0.0.1:{port}", "token": TOKENS["alice"]}))
            for k in ("CRATER_SERVER", "CRATER_TOKEN", "CRATER_CONFIG"):
                os.environ.pop(k, None)
            os.environ["HOME"] = str(home)
            self.expect(Client().job(job_id).state == "SUCCEEDED", "Client() reads ~/.config/crater/client.json")
            os.environ["CRATER_SERVER"] = "127.0.0.1:1"
            try:
                Client().job(job_id)
                self.expect(False, "CRATER_SERVER was ignored")
            except Exception as e:
                self.expect("cannot reach craterd at 127.0.0.1:1" in str(e), f"CRATER_SERVER beats the config file: {e}")
            self.expect(Client(f"127.0.0.1:{port}").job(job_id).id == job_id, "an argument beats CRATER_SERVER")
            os.environ["CRATER_SERVER"] = f"127.0.0.1:{port}"
            os.environ["CRATER_TOKEN"] = TOKENS["bob"]
            try:
                Client().job(job_id)
                self.expect(False, "CRATER_TOKEN was ignored")
            except Exception as e:
                self.expect(getattr(e, "code", "") == "PERMISSION_DENIED", f"CRATER_TOKEN beats the config file: {e}")
            other = work / "other.json"
            other.write_text(json.dumps({"server": f"127.0.0.1:{port}", "token": TOKENS["alice"]}))
            os.environ.pop("CRATER_TOKEN")
            os.environ["CRATER_CONFIG"] = str(work / "missing.json")
            try:
                Client()
                self.expect(False, "a missing CRATER_CONFIG file was ignored")
            except ValueError as e:
                self.expect("missing.json" in str(e), f"a named config file must exist: {e}")
            self.expect(Client(config=other).job(job_id).id == job_id, "Client(config=FILE)")
        finally:
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v

    def test_client_notebook(self):
        sys.path.insert(0, str(pathlib.Path(self.source_dir) / "client" / "python"))
        from crater_client import Client
        from crater_client import plots
        self.expect(matplotlib.get_backend() == "svg", f"importing crater_client.plots keeps the backend: {matplotlib.get_backend()}")

        spec = json.loads((pathlib.Path(self.source_dir) / "deploy" / "scenes" / "tiny.json").read_text())
        spec["stop"]["max_time"] = 0.03
        spec.setdefault("numerics", {})["gravity"] = 9.5
        with tempfile.TemporaryDirectory() as tmp:
            work = pathlib.Path(tmp)
            daemon, port = start_daemon(self.binary_dir, work)
            try:
                alice = Client(f"127.0.0.1:{port}", TOKENS["alice"])
                running = alice.submit(spec)
                queued = alice.submit(dict(spec, name="queued behind the first"))
                try:
                    queued.wait(timeout=2)
                    self.expect(False, "wait(timeout) returned for a queued job")
                except TimeoutError:
                    self.expect(queued.refresh().state == "QUEUED", "wait(timeout) gives up while the job is still queued")
                queued.cancel()

                stderr = io.StringIO()
                with contextlib.redirect_stderr(stderr):
                    events = list(running.watch(progress=True))
                self.expect(events[-1].data["state"] == "SUCCEEDED" and "100/100 %" in stderr.getvalue(),
                            "watch(progress=True) draws a tqdm bar to the end")
                self.check_phase_bars(stderr.getvalue(), running.id, events)
                summary = running.summary()
                self.expect(type(summary).__name__ == "RunSummary" and summary.penetration_depth_m > 0,
                            f"summary() is the typed RunSummary: delta = {summary.penetration_depth_m:.4g} m")
                result = running.result()
                self.expect(result["penetration_depth_m"] == summary.penetration_depth_m and "grains" in result,
                            "result() is the same summary as a dict, defaults included")

                path = running.fetch(work / "result.h5")
                before = set(os.listdir(work))
                with h5py.File(path, "r") as f:
                    fig, axes = plt.subplots(2, 1)
                    drawn = plots.plot_kinematics([f], ax=axes)
                    a = f["observables/projectile/acceleration/value"][:, 1]
                    self.expect(drawn is fig and np.allclose(axes[0].lines[0].get_ydata(), a / 9.5),
                                "plot_kinematics draws a_y/g into the given axes with the spec's gravity 9.5")
                    crater = plots.plot_crater(f)
                    self.expect(isinstance(crater, matplotlib.figure.Figure) and len(crater.axes) >= 2,
                                "plot_crater returns its Figure")
                    fig2, row = plt.subplots(1, 2)
                    self.expect(plots.plot_temperature(f, ax=list(row)) is fig2, "plot_temperature draws into given axes")
                self.expect(set(os.listdir(work)) == before, "nothing is written without out=")
                figures = [plots.plot_kinematics(path), plots.plot_kinematics([str(path), path]),
                           plots.plot_temperature(str(path)), plots.plot_crater(path)]
                self.expect(all(isinstance(f, matplotlib.figure.Figure) for f in figures),
                            "the plot functions take a path (or a list of them) as well and return a Figure")
                self.expect(len(figures[1].axes[0].get_legend().get_texts()) == 2, "two paths, two overlaid runs")
                self.expect(matplotlib.get_backend() == "svg", "drawing kept the caller's backend")
                self.check_configuration(port, running.id, work)
            finally:
                stop_daemon(daemon)


if __name__ == "__main__":
    run_tests()
