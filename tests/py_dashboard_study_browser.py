"""The study page in a real browser (headless Chromium, as py_dashboard_browser) against a real
craterd running a small study on tiny: 2 drop heights x 2 impact points on one bed (4 members;
n = 2 per point, so the error bars are real ones). The study list shows it; its page's chart
holds points while members still run; at the end the page's table (n, and mean, se and sd of
every observable it shows) equals the gRPC API's GetStudyTable, the chart holds one point per
point at the API's means with its standard errors, and the members' states are the API's.
Bob's browser gets no page for alice's study and his list leaves it out; the owner's cancel
button cancels a second study. Issue 33: the tables fit 1400 px, the page's CSV download is the
CLI's `study table --points --csv` to the character, and two ticked members' kinematics are
overlaid in full. (The JSON routes' rules: test_service_dashboard_studies.)
Screenshots go to <binary dir>/tests/dashboard-study-screenshots/."""
import json
import math
import pathlib
import shutil
import sys
import tempfile
import time

from crater_test_support import CraterTestCase, TOKENS, run_tests, start_daemon, stop_daemon
from py_dashboard_browser import log_in, request, start_browser, wait_for

AXES = [{"path": "projectile.drop_height", "values": [0.02, 0.05]}]
REPLICAS = {"impact_points": [{"x": 0.0, "z": 0.0}, {"x": 0.004, "z": 0.0}]}
# The observables the page's table shows (study.js) and the scale to its unit.
SHOWN = {"penetration_depth_m": 1000, "crater_diameter_m": 1000, "crater_diameter_zero_m": 1000,
         "stopping_time_s": 1000, "stopping_time_90_s": 1000, "peak_acceleration_g": 1, "rebound_m": 1000,
         "impact_speed_m_s": 1, "packing_fraction": 1}


def js(driver, expression):
    return driver.execute_script(f"return {expression};")


def check_list(driver, base, study, shots):
    driver.get(base + "/studies")
    wait_for(driver, f"document.querySelector('tr[data-study-id=\"{study.id}\"]') !== null", "the study in the list")
    driver.save_screenshot(str(shots / "study-list.png"))


def cell_data(driver, cell_id):
    return js(driver, f"Object.assign({{}}, document.getElementById('{cell_id}').dataset)")


class DashboardStudyBrowserTest(CraterTestCase):
    def watch_running_study(self, driver, base, study, shots):
        driver.get(f"{base}/studies/{study.id}")
        wait_for(driver, "Number(document.body.dataset.chartPoints || 0) > 0", "the chart's first point")
        running = js(driver, "document.body.dataset.final") is None
        self.expect(running, "the chart held a point while members still ran")
        driver.save_screenshot(str(shots / "study-running.png"))
        wait_for(driver, "document.body.dataset.final === 'shown'", "the study's final table")
        time.sleep(0.5)  # not an assertion: lets the last chart frame paint before the screenshot
        driver.save_screenshot(str(shots / "study-finished.png"))

    def check_table(self, driver, table):
        for point in table.points:
            shown_n = js(driver, f"document.querySelector('#points tr[data-point=\"{point.point}\"] td[data-n]').dataset.n")
            self.expect(int(shown_n) == point.n == 2, f"point {point.point}: n = {point.n} on the page and in the API")
            for name in SHOWN:
                s = point.observables[name]
                data = cell_data(driver, f"point-{point.point}-{name}")
                self.expect(float(data["mean"]) == s.mean and float(data["se"]) == s.se and float(data["sd"]) == s.sd,
                            f"point {point.point} {name}: mean {data['mean']} ± se {data['se']} equal GetStudyTable's")
            height = json.loads(point.parameters["projectile.drop_height"])
            row = js(driver, f"document.querySelector('#points tr[data-point=\"{point.point}\"]').cells[1].textContent")
            self.expect(json.loads(row) == height, f"point {point.point}: drop height {height} on the page")

    def check_chart(self, driver, table):
        datasets = js(driver, "Chart.getChart(document.getElementById('chart-means')).data.datasets"
                              ".map((d) => d.data.map((p) => [p.x, p.y, p.se]))")
        points = [p for d in datasets for p in d]
        self.expect(len(points) == len(table.points) == 2, f"the chart holds {len(points)} points, one per point")
        for point in table.points:
            s = point.observables["penetration_depth_m"]
            x = json.loads(point.parameters["projectile.drop_height"])
            match = [p for p in points if p[0] == x]
            self.expect(len(match) == 1 and math.isclose(match[0][1], 1000 * s.mean, rel_tol=1e-12)
                        and math.isclose(match[0][2], 1000 * s.se, rel_tol=1e-12) and s.se > 0,
                        f"h = {x}: the chart's mean {match[0][1] if match else None} mm ± {match[0][2] if match else None}"
                        " is GetStudyTable's delta")

    def check_members(self, driver, study):
        states = js(driver, "[...document.querySelectorAll('#members tbody tr')].map((r) => r.cells[r.cells.length - 1].textContent)")
        from crater.v1 import events_pb2  # on sys.path once crater_client is imported
        api = [events_pb2.JobState.Name(m.state) for m in study.refresh().info.members]
        self.expect(states == api == ["SUCCEEDED"] * 4, f"the page's member states {states} are the API's")

    def check_fits(self, driver, shots):
        """At 1400 px the table and the member list fit the page (no horizontal scrolling)."""
        widths = js(driver, "[...document.querySelectorAll('div.wide')].map((d) => [d.scrollWidth, d.clientWidth])"
                            ".concat([[document.documentElement.scrollWidth, document.documentElement.clientWidth]])")
        self.expect(all(scroll <= client for scroll, client in widths),
                    f"the study's tables fit a 1400 px window: (scroll, visible) widths {widths}")

    def check_csv(self, driver, study, port):
        """The page's CSV download is the table `crater study table --points --csv` prints: the
        same columns and exactly the same numbers (each side in its shortest exact form)."""
        import subprocess
        href = js(driver, "document.getElementById('download-csv').href")
        name = js(driver, "document.getElementById('download-csv').download")
        self.expect(href.startswith("blob:") and name == f"study-{study.id}-points.csv",
                    f"the page offers {name} for download")
        page_csv = js(driver, "tableCsv(view.table)")
        cli = subprocess.run([str(pathlib.Path(self.binary_dir) / "client" / "crater"), "--server",
                              f"127.0.0.1:{port}", "--token", TOKENS["alice"], "study", "table", study.id,
                              "--points", "--csv"], capture_output=True, text=True, timeout=60)
        def cells(text):
            rows = [line.split(",") for line in text.splitlines()]
            return rows[0], [[v if v.startswith('"') else float(v) for v in row] for row in rows[1:]]
        page_header, page_rows = cells(page_csv)
        cli_header, cli_rows = cells(cli.stdout)
        same = page_header == cli_header and len(page_rows) == len(cli_rows) == 2 and all(
            len(a) == len(b) and all(x == y or (x != x and y != y) for x, y in zip(a, b)) for a, b in zip(page_rows, cli_rows))
        self.expect(cli.returncode == 0 and same,
                    f"the page's CSV has the CLI's columns and exactly its numbers:\n{page_csv[:300]}\n{cli.stdout[:300]}")
        rows = [line.split(",") for line in cli.stdout.splitlines()[1:]]
        numbers = [v for row in rows for v in row[2 + len(AXES):] if v != "nan"]
        longer = [v for v in numbers if len(v) > len(repr(float(v)))]
        self.expect(numbers and longer == [],
                    f"the CSV's numbers are no longer than Python's shortest exact repr: {numbers[:3]}, longer: {longer[:3]}")

    def check_study_file(self, driver, study, work):
        """The ended study's page offers study.h5, and the browser, with its session, gets the
        HDF5 file DownloadStudy gives (the same bytes)."""
        href = js(driver, "document.getElementById('download-h5').href")
        shown = js(driver, "!document.getElementById('download-h5').hidden")
        self.expect(shown and href.endswith(f"/api/studies/{study.id}/study.h5"), f"the page offers {href}")
        fetched = driver.execute_async_script(
            "const done = arguments[arguments.length - 1];"
            "fetch(arguments[0]).then((r) => r.arrayBuffer()).then((b) => done(Array.from(new Uint8Array(b))));", href)
        path = study.fetch(pathlib.Path(work) / "study-from-grpc.h5")
        self.expect(bytes(fetched) == path.read_bytes() and bytes(fetched[:4]) == b"\x89HDF",
                    f"the page's study.h5 ({len(fetched)} bytes) is DownloadStudy's ({path.stat().st_size} bytes)")

    def check_overlay(self, driver, study):
        """Two ticked members' V_y, a_y/g and depth overlaid, every kinematics sample of each."""
        from selenium.webdriver.common.by import By
        members = study.refresh().info.members[:2]
        for m in members:
            driver.find_element(By.CSS_SELECTOR, f'input.pick[data-member="{m.index}"]').click()
        driver.find_element(By.ID, "overlay").click()
        wait_for(driver, "document.body.dataset.overlayRuns === '2'", "the overlay of two runs")
        counts = [int(c) for c in js(driver, "document.body.dataset.overlayPoints").split()]
        expected = [sum(len(e.data["time"]) for e in study._client.job(m.job_id).watch() if e.kind == "kinematics")
                    for m in members]
        self.expect(counts == expected and min(counts) > 0, f"each overlaid run has all its samples: {counts} = {expected}")
        for chart in ("overlay-velocity", "overlay-acceleration", "overlay-depth"):
            lines = js(driver, f"Chart.getChart(document.getElementById('{chart}')).data.datasets.map((d) => [d.data.length, d.borderColor])")
            self.expect([n for n, _ in lines] == expected and lines[0][1] != lines[1][1],
                        f"{chart}: one line per run, in distinct colours: {lines}")

    def check_other_user(self, driver, base, study, shots):
        log_in(self, driver, base, "bob")
        driver.get(f"{base}/studies/{study.id}")
        self.expect("belongs to another user" in driver.page_source, "bob's browser gets no page for alice's study")
        driver.get(base + "/studies")
        wait_for(driver, "document.getElementById('user').textContent !== ''", "bob's study list")
        self.expect(js(driver, f"document.querySelector('tr[data-study-id=\"{study.id}\"]')") is None,
                    "bob's study list leaves alice's study out")

    def check_cancel_button(self, driver, base, alice, spec, shots):
        from selenium.webdriver.common.by import By
        study = alice.submit_study(spec, axes=AXES, name="to be cancelled")
        log_in(self, driver, base, "alice")
        driver.get(f"{base}/studies/{study.id}")
        wait_for(driver, "!document.getElementById('cancel').hidden", "the owner's cancel button")
        driver.find_element(By.ID, "cancel").click()
        wait_for(driver, "document.body.dataset.state === 'CANCELLED'", "the page to show CANCELLED", timeout=120)
        driver.save_screenshot(str(shots / "study-cancelled.png"))
        self.expect(study.wait(timeout=120).state == "CANCELLED", "the cancel button cancelled the study (gRPC says CANCELLED)")

    def test_dashboard_study_browser(self):
        sys.path.insert(0, str(pathlib.Path(self.source_dir) / "client" / "python"))
        from crater_client import Client

        spec = json.loads((pathlib.Path(self.source_dir) / "deploy" / "scenes" / "tiny.json").read_text())
        spec["stop"]["max_time"] = 0.02  # short impacts keep the test quick
        shots = pathlib.Path(self.binary_dir) / "tests" / "dashboard-study-screenshots"
        shutil.rmtree(shots, ignore_errors=True)
        shots.mkdir(parents=True)
        with tempfile.TemporaryDirectory() as tmp:
            work = pathlib.Path(tmp)
            daemon, port = start_daemon(self.binary_dir, work, ['dashboard { listen_address: "127.0.0.1:0" }'])
            driver = None
            try:
                web_port = int(daemon.stdout.readline().rsplit(" ", 1)[1])
                base = f"http://127.0.0.1:{web_port}"
                self.expect(request(web_port, "GET", "/studies")[0] == 303, "the study list sends a visitor without a session to /login")
                alice = Client(f"127.0.0.1:{port}", TOKENS["alice"])
                study = alice.submit_study(spec, axes=AXES, replicas=REPLICAS, name="drop height on tiny")
                driver = start_browser(work / "chromium-profile")
                driver.set_window_size(1400, 1250)  # the study page is shorter than a job's
                log_in(self, driver, base, "alice")
                check_list(driver, base, study, shots)
                self.watch_running_study(driver, base, study, shots)
                self.expect(study.wait(timeout=600).state == "SUCCEEDED", "the study succeeded")
                table = study.raw_table()
                self.expect(table.complete, "GetStudyTable: complete")
                self.check_table(driver, table)
                self.check_chart(driver, table)
                self.check_members(driver, study)
                self.check_fits(driver, shots)
                self.check_csv(driver, study, port)
                self.check_study_file(driver, study, work)
                self.check_overlay(driver, study)
                driver.save_screenshot(str(shots / "study-overlay.png"))
                self.check_other_user(driver, base, study, shots)
                self.check_cancel_button(driver, base, alice, spec, shots)
            finally:
                if driver:
                    driver.quit()
                stop_daemon(daemon)
        print("screenshots in", shots)


if __name__ == "__main__":
    run_tests()
