"""The example notebook (client/python/examples/first_impact.ipynb) executed as Jupyter runs it
(Debian's nbconvert and ipykernel, a real kernel process) against a live craterd with a tiny
impact (issue 33: "works in Jupyter" is tested): every cell runs without an error, Client()
finds the daemon through CRATER_SERVER and CRATER_TOKEN as a user's notebook would, the
progress bars reach 100 % for the bed's settling and the impact, the plots display inline (PNG
outputs: the library chose no backend), and read_result's table holds the kinematics. Also the
API reference: Sphinx (Debian's) renders the package's docstrings (docs/api) without a warning,
with a page entry for every public name."""
import os
import pathlib
import re
import subprocess
import sys
import tempfile

from crater_test_support import CraterTestCase, TOKENS, run_tests, start_daemon, stop_daemon


def cell_text(cell):
    """What a code cell printed: its streams and the text/plain of its results."""
    parts = []
    for out in cell.get("outputs", []):
        if out["output_type"] == "stream":
            parts.append(out["text"])
        elif "data" in out:
            parts.append(out["data"].get("text/plain", ""))
    return "".join(parts)


class ExampleNotebookTest(CraterTestCase):
    def test_notebook_runs_against_a_daemon(self):
        import nbformat
        source = pathlib.Path(self.source_dir)
        notebook = source / "client" / "python" / "examples" / "first_impact.ipynb"
        with tempfile.TemporaryDirectory() as tmp:
            work = pathlib.Path(tmp)
            daemon, port = start_daemon(self.binary_dir, work)
            try:
                env = dict(os.environ, CRATER_SERVER=f"127.0.0.1:{port}", CRATER_TOKEN=TOKENS["alice"],
                           CRATER_SCENE=str(source / "deploy" / "scenes" / "tiny.json"), HOME=str(work),
                           PYTHONPATH=str(source / "client" / "python"))
                env.pop("MPLBACKEND", None)  # the kernel's own inline backend
                executed = work / "executed.ipynb"
                # The kernel runs where the notebook is: a copy in the work directory, so that
                # the files it fetches (result.h5) land there and not in the source tree.
                copy = work / notebook.name
                copy.write_bytes(notebook.read_bytes())
                run = subprocess.run(
                    ["/usr/bin/python3", "-m", "nbconvert", "--to", "notebook", "--execute",
                     "--ExecutePreprocessor.timeout=900", "--ExecutePreprocessor.kernel_name=python3",
                     "--output", str(executed), str(copy)],
                    cwd=work, env=env, capture_output=True, text=True, timeout=1200)
                self.assertEqual(run.returncode, 0, f"nbconvert --execute: {run.stderr[-3000:]}")
                nb = nbformat.read(executed, as_version=4)
                code = [c for c in nb.cells if c.cell_type == "code"]
                errors = [o for c in code for o in c.get("outputs", []) if o["output_type"] == "error"]
                self.expect(errors == [] and all(c.get("execution_count") for c in code),
                            f"all {len(code)} code cells ran without an error")
                self.expect(f"127.0.0.1:{port}" in cell_text(code[0]), "Client() found the daemon through CRATER_SERVER")
                watch = code[1]
                bars = "".join(o.get("text", "") for o in watch.get("outputs", []) if o["output_type"] == "stream")
                self.expect("SUCCEEDED" in cell_text(watch), "the notebook's job SUCCEEDED")
                for phase in ("settle", "impact"):
                    self.expect(re.search(rf"{phase}: *100%", bars) is not None or
                                re.search(rf"{phase}.*100/100 %", bars) is not None,
                                f"the {phase} phase has its own bar, which reached 100 %")
                self.expect("delta = " in cell_text(code[2]) and " mm" in cell_text(code[2]),
                            "the summary cell printed delta in mm")
                self.expect("depth_m" in cell_text(code[3]) and "vy_m_s" in cell_text(code[3]),
                            "read_result's kinematics table is shown")
                images = [c for c in code[-2:] if any("image/png" in o.get("data", {}) for o in c.get("outputs", []))]
                self.expect(len(images) == 2, "both plots display inline as PNG (the inline backend was kept)")
            finally:
                stop_daemon(daemon)

    def test_api_reference(self):
        source = pathlib.Path(self.source_dir)
        with tempfile.TemporaryDirectory() as tmp:
            out = pathlib.Path(tmp) / "html"
            env = dict(os.environ, PYTHONPATH=str(source / "client" / "python"))
            run = subprocess.run(["/usr/bin/python3", "-m", "sphinx", "-b", "html", "-W", "--keep-going", "-q",
                                  "-d", str(pathlib.Path(tmp) / "doctrees"), str(source / "docs" / "api"), str(out)],
                                 env=env, capture_output=True, text=True, timeout=600)
            self.expect(run.returncode == 0, f"sphinx -W builds the API reference without a warning: {run.stderr[-3000:]}")
            page = (out / "index.html").read_text() if (out / "index.html").exists() else ""
            sys.path.insert(0, str(source / "client" / "python"))
            import crater_client
            for name in crater_client.__all__:
                if name == "__version__":
                    continue
                self.expect(f'id="crater_client.{name}"' in page or re.search(rf'id="crater_client\.\w+\.{name}"', page),
                            f"the reference documents crater_client.{name}")
            self.expect(crater_client.__version__ in page, f"the reference names version {crater_client.__version__}")


if __name__ == "__main__":
    run_tests()
