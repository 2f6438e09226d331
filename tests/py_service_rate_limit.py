"""craterd limits how often one user may submit: beyond the configured submissions per minute
the call is refused with RESOURCE_EXHAUSTED naming the limit, other users are not affected,
and the daemon stays healthy. (Malformed specs are enough to count: no solver runs.)"""
import pathlib
import sys
import tempfile

from crater_test_support import TOKENS, check, run_test, start_daemon, stop_daemon


def main(args):
    sys.path.insert(0, str(pathlib.Path(args.source_dir) / "client" / "python"))
    from crater_client import Client, CraterError
    with tempfile.TemporaryDirectory() as tmp:
        daemon, port = start_daemon(args.binary_dir, pathlib.Path(tmp), ["default_max_submissions_per_minute: 3"])
        try:
            alice = Client(f"127.0.0.1:{port}", TOKENS["alice"], timeout=10)
            codes = []
            for _ in range(4):
                try:
                    alice.submit("{ not json")
                except CraterError as e:
                    codes.append((e.code, e.details))
            check([c for c, _ in codes[:3]] == ["INVALID_ARGUMENT"] * 3, "the first three submissions are judged")
            check(codes[3][0] == "RESOURCE_EXHAUSTED" and "at most 3 per minute" in codes[3][1],
                  f"the fourth is refused: {codes[3][1]}")
            try:
                Client(f"127.0.0.1:{port}", TOKENS["bob"], timeout=10).submit("{ not json")
            except CraterError as e:
                check(e.code == "INVALID_ARGUMENT", "another user still submits")
            check(alice.jobs() == [], "the daemon still serves alice's other calls")
        finally:
            stop_daemon(daemon)


if __name__ == "__main__":
    run_test(main)
