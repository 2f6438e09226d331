"""craterd with TLS configured: a client that trusts the server's certificate talks to it; a
plaintext client cannot. The certificate is a throw-away self-signed one made with openssl."""
import pathlib
import subprocess
import sys

from crater_test_support import CraterTestCase, TOKENS, run_tests, start_daemon, stop_daemon


def self_signed_certificate(work):
    key, cert = work / "key.pem", work / "cert.pem"
    subprocess.run(["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "1",
                    "-keyout", str(key), "-out", str(cert), "-subj", "/CN=localhost",
                    "-addext", "subjectAltName=DNS:localhost,IP:127.0.0.1"],
                   check=True, capture_output=True)
    return key, cert


class ServiceTlsTest(CraterTestCase):
    def test_service_tls(self):
        sys.path.insert(0, str(pathlib.Path(self.source_dir) / "client" / "python"))
        from crater_client import Client, CraterError
        import tempfile
        with tempfile.TemporaryDirectory() as tmp:
            work = pathlib.Path(tmp)
            key, cert = self_signed_certificate(work)
            daemon, port = start_daemon(self.binary_dir, work, [f'tls {{ cert_file: "{cert}" key_file: "{key}" }}'])
            try:
                secure = Client(f"localhost:{port}", TOKENS["alice"], timeout=10, root_certificates=cert.read_bytes())
                self.expect(secure.jobs() == [], "a client trusting the server's certificate lists jobs over TLS")
                self.expect(secure.beds() == [], "and lists beds")
                try:
                    Client(f"127.0.0.1:{port}", TOKENS["alice"], timeout=5).jobs()
                    self.expect(False, "a plaintext client was served by a TLS server")
                except CraterError as e:
                    self.expect(e.code in ("UNAVAILABLE", "DEADLINE_EXCEEDED"), f"a plaintext client is refused: {e.code}")
            finally:
                stop_daemon(daemon)


if __name__ == "__main__":
    run_tests()
