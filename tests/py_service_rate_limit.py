"""craterd limits how often one user may submit, counting accepted and refused submissions
apart: with a limit of 3 per minute, 30 typos (malformed specs, refused at once) are each
judged and only the 31st is refused with RESOURCE_EXHAUSTED naming the refusals; accepted
submissions count to 3, the 4th is refused naming the limit; other users are not affected and
the daemon stays healthy. (Issue 12: refusals used to count, so 3 typos locked a user out.)"""
import json
import pathlib
import sys
import tempfile

from crater_test_support import CraterTestCase, TOKENS, run_tests, start_daemon, stop_daemon


class ServiceRateLimitTest(CraterTestCase):
    def test_service_rate_limit(self):
        sys.path.insert(0, str(pathlib.Path(self.source_dir) / "client" / "python"))
        from crater_client import Client, CraterError
        spec = json.loads((pathlib.Path(self.source_dir) / "deploy" / "scenes" / "tiny.json").read_text())
        spec["stop"] = {**spec.get("stop", {}), "max_time": 0.01}
        with tempfile.TemporaryDirectory() as tmp:
            daemon, port = start_daemon(self.binary_dir, pathlib.Path(tmp), ["default_max_submissions_per_minute: 3"])
            try:
                alice = Client(f"127.0.0.1:{port}", TOKENS["alice"], timeout=10)
                codes = []
                for _ in range(31):
                    try:
                        alice.submit("{ not json")
                    except CraterError as e:
                        codes.append((e.code, e.details))
                self.expect([c for c, _ in codes[:30]] == ["INVALID_ARGUMENT"] * 30, "30 refused submissions are each judged")
                self.expect(codes[30][0] == "RESOURCE_EXHAUSTED" and "30 refused submissions" in codes[30][1],
                            f"the 31st is refused for the refusals: {codes[30][1]}")
                bob = Client(f"127.0.0.1:{port}", TOKENS["bob"], timeout=10)
                jobs = [bob.submit(json.dumps(spec)) for _ in range(3)]
                self.expect(len(jobs) == 3, "another user's three valid submissions are accepted")
                try:
                    bob.submit(json.dumps(spec))
                    self.expect(False, "a fourth accepted submission within the minute is refused")
                except CraterError as e:
                    self.expect(e.code == "RESOURCE_EXHAUSTED" and "at most 3 per minute" in e.details,
                                f"the fourth is refused naming the limit: {e.details}")
                for job in jobs:
                    try:
                        job.cancel()
                    except CraterError:
                        pass  # already ended
                self.expect(alice.jobs() == [], "the daemon still serves alice's other calls")
            finally:
                stop_daemon(daemon)


if __name__ == "__main__":
    run_tests()
