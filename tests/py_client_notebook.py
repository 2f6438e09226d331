"""The Python client as a notebook uses it (issue 12), against a real craterd: importing the
plots keeps the caller's matplotlib backend, plot functions draw into given axes and return the
Figure (a_y in units of the spec's own gravity), wait(timeout) gives up while the job is still
queued (heartbeats only), summary() is the typed message, result() works with Debian's
protobuf, and watch(progress=True) draws a tqdm bar."""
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
            finally:
                stop_daemon(daemon)


if __name__ == "__main__":
    run_tests()
