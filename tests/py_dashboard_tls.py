"""The dashboard under the config's tls: served over HTTPS with the gRPC certificate (a client
trusting it logs in and gets a Secure session cookie); plain HTTP to the same port gets no page."""
import http.client
import pathlib
import ssl
import tempfile
import urllib.parse

from crater_test_support import CraterTestCase, TOKENS, run_tests, start_daemon, stop_daemon
from py_service_tls import self_signed_certificate


class DashboardTlsTest(CraterTestCase):
    def test_dashboard_tls(self):
        with tempfile.TemporaryDirectory() as tmp:
            work = pathlib.Path(tmp)
            key, cert = self_signed_certificate(work)
            daemon, _ = start_daemon(self.binary_dir, work, [
                f'tls {{ cert_file: "{cert}" key_file: "{key}" }}',
                'dashboard { listen_address: "127.0.0.1:0" }'])
            try:
                web_port = int(daemon.stdout.readline().rsplit(" ", 1)[1])
                context = ssl.create_default_context(cafile=str(cert))
                https = http.client.HTTPSConnection("localhost", web_port, context=context, timeout=30)
                https.request("GET", "/login")
                page = https.getresponse()
                body = page.read().decode()
                self.expect(page.status == 200 and "Log in" in body, "the login page is served over HTTPS")
                self.expect("default-src 'none'" in page.getheader("Content-Security-Policy", ""),
                            "with the strict Content-Security-Policy")
                form = urllib.parse.urlencode({"token": TOKENS["alice"]})
                https.request("POST", "/api/login", body=form,
                              headers={"Content-Type": "application/x-www-form-urlencoded"})
                login = https.getresponse()
                login.read()
                cookie = login.getheader("Set-Cookie", "")
                self.expect(login.status == 303 and "HttpOnly" in cookie and "SameSite=Strict" in cookie and
                            "Secure" in cookie, "logging in over HTTPS sets a Secure, HttpOnly, SameSite=Strict cookie")
                https.request("POST", "/api/logout", body="", headers={"Cookie": cookie.split(";", 1)[0]})
                logout = https.getresponse()
                logout.read()
                cleared = logout.getheader("Set-Cookie", "")
                self.expect("Max-Age=0" in cleared and "Secure" in cleared,
                            f"logging out over HTTPS clears it with a Secure cookie too: {cleared}")
                https.close()
                plain = http.client.HTTPConnection("127.0.0.1", web_port, timeout=10)
                try:
                    plain.request("GET", "/login")
                    served = plain.getresponse().status == 200
                except (OSError, http.client.HTTPException):
                    served = False
                self.expect(not served, "plain HTTP to the HTTPS port gets no page")
            finally:
                stop_daemon(daemon)


if __name__ == "__main__":
    run_tests()
