"""The web dashboard in a real browser (Debian's headless Chromium through chromedriver and
python3-selenium) against a real craterd running a real tiny impact: log in, see the job in the
list, open its page while it runs, wait until the charts hold points, reload mid-run, and at the
end check that the page's numbers (delta, D_c, t_c, kinematics points, last seq) equal the gRPC
API's and that its event stream had no gap and no duplicate, although the daemon ended every
stream after a few events (the browser resumed each with Last-Event-ID). The beds page lists
the job's bed; the security rules over plain HTTP: no session → 401, another user's job → 403,
bad ids → 400/404, no state change on GET, cross-origin POST refused, Last-Event-ID resumption
at the byte level; bob's browser gets no page for alice's job; the owner's cancel button
cancels a second job. Issue 33: the finished job's page shows 100 % (also opened afresh), its
maps have axes and colour bars in the plots' palettes, the job list shows the scene's h and D_p,
the results, and the cancelled job's reason.
Screenshots go to <binary dir>/tests/dashboard-screenshots/."""
import http.client
import json
import pathlib
import shutil
import sys
import tempfile
import time

from crater_test_support import CraterTestCase, TOKENS, run_tests, start_daemon, stop_daemon

EVENTS_PER_STREAM = 10  # the daemon ends each event stream after this many events


def start_browser(profile_dir):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    options = webdriver.ChromeOptions()
    options.binary_location = "/usr/bin/chromium"
    for flag in ["--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--disable-dev-shm-usage", f"--user-data-dir={profile_dir}", "--window-size=1400,2300"]:
        options.add_argument(flag)
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)


def wait_for(driver, condition, what, timeout=600):
    """Polls a JavaScript expression (the job runs as fast as the machine allows; the limit
    only stops a broken run from hanging CI)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = driver.execute_script(f"return {condition};")
        if value:
            return value
        time.sleep(0.2)
    raise AssertionError(f"timed out waiting for {what} ({condition})")


def body_data(driver, key):
    return driver.execute_script(f"return document.body.dataset.{key};")


def chart_points(driver, canvas_id):
    return driver.execute_script(
        f"const c = Chart.getChart(document.getElementById('{canvas_id}'));"
        "return c ? c.data.datasets[0].data.length : 0;")


def request(port, method, path, session=None, headers=None):
    connection = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
    all_headers = dict(headers or {})
    if session:
        all_headers["Cookie"] = f"crater_session={session}"
    connection.request(method, path, headers=all_headers)
    response = connection.getresponse()
    body = response.read()
    connection.close()
    return response.status, body


def sse_ids(body):
    return [int(line[4:]) for line in body.decode().splitlines() if line.startswith("id: ")]


def log_in(test, driver, base, user):
    """Logs user in through the login page; test (a CraterTestCase) checks the session cookie."""
    from selenium.webdriver.common.by import By
    driver.delete_all_cookies()
    driver.get(base + "/login")
    driver.find_element(By.ID, "token").send_keys(TOKENS[user])
    driver.find_element(By.ID, "login-button").click()
    wait_for(driver, "location.pathname === '/' && document.getElementById('user').textContent !== ''",
             f"{user}'s job list")
    cookies = driver.get_cookies()
    session = [c for c in cookies if c["name"] == "crater_session"]
    test.expect(len(session) == 1 and session[0]["httpOnly"] and session[0].get("sameSite") == "Strict",
                f"{user} logged in: an HttpOnly, SameSite=Strict session cookie")
    test.expect(driver.execute_script("return document.cookie;") == "", "scripts cannot read the session cookie")
    return session[0]["value"]


class DashboardBrowserTest(CraterTestCase):
    def watch_running_job(self, driver, base, job_id, shots):
        driver.get(f"{base}/jobs/{job_id}")
        wait_for(driver, "Number(document.body.dataset.kinematicsPoints || 0) > 0 || document.body.dataset.result",
                 "the first kinematics points")
        running = body_data(driver, "state") == "RUNNING"
        if running:
            wait_for(driver, "Chart.getChart(document.getElementById('chart-depth')).data.datasets[0].data.length > 0",
                     "the depth chart to hold points")
            driver.save_screenshot(str(shots / "job-running.png"))
            print("screenshot: job-running.png at", body_data(driver, "kinematicsPoints"), "points")
            driver.refresh()  # a reload mid-run: the page rebuilds its series from the log
            wait_for(driver, "Number(document.body.dataset.lastSeq || 0) > 0", "events after the reload")
        self.expect(running, "the job page was open while the impact ran")
        wait_for(driver, "document.body.dataset.result === 'shown'", "the finished job's result")
        time.sleep(0.5)  # not an assertion: lets the last chart frame paint before the screenshot
        driver.save_screenshot(str(shots / "job-finished.png"))

    def check_page_against_api(self, driver, job, result, events):
        seqs = [e.seq for e in events]
        points = sum(len(e.data["time"]) for e in events if e.kind == "kinematics")
        self.expect(int(body_data(driver, "lastSeq")) == seqs[-1] == job.info.last_seq,
                    f"the page received every event up to seq {seqs[-1]}")
        self.expect(body_data(driver, "gaps") == "0" and body_data(driver, "duplicates") == "0",
                    "the page's event series has no gap and no duplicate")
        connects = int(body_data(driver, "connects"))
        self.expect(connects >= len(seqs) // EVENTS_PER_STREAM,
                    f"the browser resumed the stream {connects - 1} times with Last-Event-ID")
        self.expect(int(body_data(driver, "kinematicsPoints")) == points, f"{points} kinematics points, as WatchJob sent")
        for canvas in ["chart-depth", "chart-velocity", "chart-acceleration"]:
            self.expect(chart_points(driver, canvas) == points, f"chart {canvas} holds all {points} points")
        for key in ["penetration_depth_m", "crater_diameter_m", "stopping_time_s"]:
            shown = driver.execute_script(
                f"return document.querySelector('#summary-{key} td[data-value]').dataset.value;")
            self.expect(float(shown) == result[key], f"{key} on the page ({shown}) equals GetResult's {result[key]}")
        self.expect(chart_points(driver, "chart-profile") > 3, "the crater profile is drawn")
        self.check_finished_progress(driver, "the finished page")
        self.check_maps(driver)
        self.expect(int(body_data(driver, "slices")) == sum(1 for e in events if e.kind == "temperature"),
                    "every theta slice reached the slider")

    def check_finished_progress(self, driver, where):
        """A SUCCEEDED job's progress line reads 100 %, not the last progress event's fraction."""
        shown = driver.execute_script("return [document.getElementById('progress').value,"
                                      " document.getElementById('progress-text').textContent,"
                                      " document.getElementById('eta').textContent];")
        self.expect(shown[0] == 1 and shown[1] == "done · 100 %" and shown[2] == "–",
                    f"{where} shows the job done at 100 % with no ETA: {shown}")

    def check_maps(self, driver):
        """The θ slice and the crater map have axes in mm and a colour bar, in the Python plots'
        palettes (inferno for θ from 0, RdBu_r symmetric about zero for the height change)."""
        theta = driver.execute_script("return Object.assign({}, document.getElementById('theta').dataset);")
        crater_map = driver.execute_script("return Object.assign({}, document.getElementById('crater-map').dataset);")
        self.expect(theta.get("palette") == "inferno" and theta.get("xLabel") == "x (mm)" and theta.get("yLabel") == "y (mm)"
                    and theta.get("barLabel") == "θ (m²/s²)" and float(theta["barMin"]) == 0 < float(theta["barMax"]),
                    f"the θ map has axes in mm and a colour bar from 0: {theta}")
        x0, x1 = map(float, crater_map.get("xRange", "0 0").split())
        self.expect(crater_map.get("palette") == "RdBu_r" and crater_map.get("yLabel") == "z (mm)"
                    and float(crater_map["barMin"]) == -float(crater_map["barMax"]) < 0 and x1 - x0 > 10,
                    f"the crater map has axes in mm and a colour bar symmetric about zero: {crater_map}")
        width = driver.execute_script("return document.getElementById('theta').width;")
        self.expect(width > 600, f"the θ map is drawn at {width} px with its axes, not one pixel per cell")

    def check_job_list(self, driver, base, job, result, shots):
        """The list shows the scene's key parameters and the results, so runs can be told apart."""
        driver.get(base + "/")
        row = f"document.querySelector('tr[data-job-id=\"{job.id}\"]')"
        wait_for(driver, f"{row} && {row}.querySelector('td.note').textContent.startsWith('δ')", "the job's results in the list")
        parameters = driver.execute_script(f"return {row}.querySelector('td.parameters').textContent;")
        note = driver.execute_script(f"return {row}.querySelector('td.note').textContent;")
        self.expect(parameters == "h 50.0 mm · D_p 15.0 mm", f"the list shows the drop height and D_p: {parameters!r}")
        shown = float(note.split()[1]) if note.startswith("δ ") else float("nan")
        self.expect(abs(shown - 1000 * result["penetration_depth_m"]) <= 0.005 * abs(shown) and " · D_c " in note,
                    f"the list shows δ as GetResult gives it (3 digits): {note!r}")
        driver.save_screenshot(str(shots / "job-list-finished.png"))

    def check_http_rules(self, port, job_id, last_seq, alice, bob):
        self.expect(request(port, "GET", f"/api/jobs/{job_id}")[0] == 401, "no session: the job's JSON is refused (401)")
        self.expect(request(port, "GET", f"/api/jobs/{job_id}/events")[0] == 401, "no session: its event stream is refused")
        self.expect(request(port, "GET", "/api/jobs", session="f" * 64)[0] == 401, "an unknown session is refused")
        self.expect(request(port, "GET", f"/api/jobs/{job_id}", bob)[0] == 403, "bob cannot read alice's job (403)")
        self.expect(request(port, "GET", f"/api/jobs/{job_id}/files/result.h5", bob)[0] == 403, "nor download its result")
        self.expect(request(port, "POST", f"/api/jobs/{job_id}/cancel", bob)[0] == 403, "nor cancel it")
        self.expect(job_id not in request(port, "GET", "/api/jobs", bob)[1].decode(), "nor see it in his list")
        self.expect(request(port, "GET", "/api/jobs/NOT-AN-ID", alice)[0] == 400, "a malformed job id: 400")
        self.expect(request(port, "GET", "/api/jobs/0123456789abcdef", alice)[0] == 404, "an unknown job id: 404")
        self.expect(request(port, "GET", f"/api/jobs/{job_id}/files/..%2f..%2fjobs.sqlite", alice)[0] == 404,
                    "a file outside the result files: 404")
        self.expect(request(port, "GET", "/static/..%2f..%2f..%2fetc%2fpasswd")[0] == 404, "a path out of the pages: 404")
        self.expect(request(port, "GET", f"/api/jobs/{job_id}/cancel", alice)[0] == 404, "cancel is not reachable by GET")
        self.expect(request(port, "POST", f"/api/jobs/{job_id}/cancel", alice,
                            {"Origin": "http://evil.example"})[0] == 403, "a cross-origin POST is refused")
        self.expect(request(port, "POST", f"/api/jobs/{job_id}/cancel", alice)[0] == 409, "cancelling a finished job: 409")
        status, body = request(port, "GET", f"/api/jobs/{job_id}/events", alice, {"Last-Event-ID": "7"})
        self.expect(status == 200 and sse_ids(body) == list(range(8, min(7 + EVENTS_PER_STREAM, last_seq) + 1)),
                    "Last-Event-ID 7 resumes at seq 8, contiguously")
        self.expect(request(port, "GET", f"/api/jobs/{job_id}/events", alice, {"Last-Event-ID": str(last_seq)})[0] == 204,
                    "a finished job's stream resumed at its last event: 204 (EventSource stops)")
        status, _ = request(port, "GET", f"/api/jobs/{job_id}/events", alice, {"Last-Event-ID": "x"})
        self.expect(status == 400, "a malformed Last-Event-ID: 400")
        status, body = request(port, "GET", f"/api/jobs/{job_id}/files/result.h5", alice)
        self.expect(status == 200 and body[:8] == b"\x89HDF\r\n\x1a\n", "alice downloads result.h5 (an HDF5 file)")

    def check_beds_page(self, driver, base, bed_hash, shots):
        driver.get(base + "/beds")
        wait_for(driver, "document.querySelectorAll('#beds tbody tr').length > 0", "the prepared beds")
        self.expect(driver.execute_script("return document.querySelector('#beds tbody td').textContent;") == bed_hash,
                    f"the beds page lists the job's bed {bed_hash}")
        driver.save_screenshot(str(shots / "beds.png"))

    def check_other_user_page(self, driver, base, job_id, shots):
        log_in(self, driver, base, "bob")
        driver.get(f"{base}/jobs/{job_id}")
        self.expect("belongs to another user" in driver.page_source, "bob's browser gets no page for alice's job")
        driver.save_screenshot(str(shots / "other-user.png"))

    def check_cancel_button(self, driver, base, alice, spec, shots):
        """The owner's cancel button: a POST from the page, and the job ends CANCELLED."""
        from selenium.webdriver.common.by import By
        job = alice.submit(spec)
        log_in(self, driver, base, "alice")
        driver.get(f"{base}/jobs/{job.id}")
        wait_for(driver, "!document.getElementById('cancel').hidden", "the owner's cancel button")
        driver.find_element(By.ID, "cancel").click()
        wait_for(driver, "document.body.dataset.state === 'CANCELLED'", "the page to show CANCELLED")
        driver.save_screenshot(str(shots / "job-cancelled.png"))
        self.expect(job.wait().state == "CANCELLED", "the cancel button cancelled the job (gRPC GetJob says CANCELLED)")
        driver.get(base + "/")
        row = f"document.querySelector('tr[data-job-id=\"{job.id}\"]')"
        wait_for(driver, f"{row} !== null", "the cancelled job in the list")
        note = driver.execute_script(f"return {row}.querySelector('td.note').textContent;")
        self.expect(note == job.info.reason and note != "", f"the list shows why the job was cancelled: {note!r}")

    def test_dashboard_browser(self):
        sys.path.insert(0, str(pathlib.Path(self.source_dir) / "client" / "python"))
        from crater_client import Client

        spec = json.loads((pathlib.Path(self.source_dir) / "deploy" / "scenes" / "tiny.json").read_text())
        spec["stop"]["max_time"] = 0.05  # a short impact keeps the test quick
        shots = pathlib.Path(self.binary_dir) / "tests" / "dashboard-screenshots"
        shutil.rmtree(shots, ignore_errors=True)
        shots.mkdir(parents=True)
        with tempfile.TemporaryDirectory() as tmp:
            work = pathlib.Path(tmp)
            daemon, port = start_daemon(self.binary_dir, work, [
                f'dashboard {{ listen_address: "127.0.0.1:0" events_per_stream: {EVENTS_PER_STREAM} }}'])
            driver = None
            try:
                web_port = int(daemon.stdout.readline().rsplit(" ", 1)[1])
                base = f"http://127.0.0.1:{web_port}"
                self.expect(request(web_port, "GET", "/")[0] == 303, "the job list sends a visitor without a session to /login")
                alice = Client(f"127.0.0.1:{port}", TOKENS["alice"])
                job = alice.submit(spec)
                driver = start_browser(work / "chromium-profile")
                alice_session = log_in(self, driver, base, "alice")
                wait_for(driver, f"document.querySelector('tr[data-job-id=\"{job.id}\"]') !== null", "the job in the list")
                driver.save_screenshot(str(shots / "job-list.png"))
                self.watch_running_job(driver, base, job.id, shots)
                events = list(job.watch())
                job.refresh()
                self.check_page_against_api(driver, job, job.result(), events)
                driver.refresh()  # the finished job's page opened afresh: its log replayed
                wait_for(driver, "document.body.dataset.result === 'shown'", "the finished job's result after a reload")
                self.check_finished_progress(driver, "the finished job's page opened afresh")
                self.check_job_list(driver, base, job, job.result(), shots)
                self.check_beds_page(driver, base, job.info.bed_hash, shots)
                bob_session = log_in(self, driver, base, "bob")
                self.check_http_rules(web_port, job.id, events[-1].seq, alice_session, bob_session)
                self.check_other_user_page(driver, base, job.id, shots)
                self.check_cancel_button(driver, base, alice, spec, shots)
            finally:
                if driver:
                    driver.quit()
                stop_daemon(daemon)
        print("screenshots in", shots)


if __name__ == "__main__":
    run_tests()
