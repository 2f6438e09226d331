#!/usr/bin/env bash
# Builds the libFuzzer harnesses (tests/fuzz: the spec's JSON adapter and the event-log reader)
# with clang, AddressSanitizer and UBSan into ./build-fuzz, and runs each for FUZZ_SECONDS
# (default 300) on one core at low priority, seeded from deploy/scenes/*.json and from event
# logs written by the generated Python modules. Findings land in build-fuzz/findings/<harness>/.
#   deploy/fuzz.sh [HARNESS ...]     (default: fuzz_spec_json fuzz_event_log)
#   FUZZ_SECONDS=60 deploy/fuzz.sh   (a shorter run); FUZZ_BUILD_ONLY=1 builds only
set -euo pipefail
cd "$(dirname "$0")/.."
harnesses=("$@")
[ ${#harnesses[@]} -gt 0 ] || harnesses=(fuzz_spec_json fuzz_event_log)
seconds=${FUZZ_SECONDS:-300}
CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=Release -DCRATER_FUZZ=ON >/dev/null
for harness in "${harnesses[@]}"; do
  nice -n 10 cmake --build build-fuzz -j"$(nproc)" --target "$harness"
done
[ -z "${FUZZ_BUILD_ONLY:-}" ] || exit 0

corpus=build-fuzz/corpus
mkdir -p "$corpus/fuzz_spec_json" "$corpus/fuzz_event_log"
cp deploy/scenes/*.json "$corpus/fuzz_spec_json/"
# Seed event logs: a queued/running/progress/summary/succeeded log, and the same cut short.
/usr/bin/python3 - "$corpus/fuzz_event_log" <<'PY'
import pathlib, sys
sys.path.insert(0, "client/python")
from crater_client import _stubs  # noqa: F401
from crater.v1 import events_pb2
from google.protobuf.internal.encoder import _VarintBytes
out = pathlib.Path(sys.argv[1])
events = []
for seq, state in enumerate([events_pb2.QUEUED, events_pb2.RUNNING], start=1):
    e = events_pb2.JobEvent(seq=seq, unix_time_s=1.7e9)
    e.state.state = state
    events.append(e)
p = events_pb2.JobEvent(seq=3)
p.progress.phase, p.progress.step, p.progress.fraction_done = "impact", 100, 0.5
k = events_pb2.JobEvent(seq=4)
k.kinematics.step.extend([1, 2]); k.kinematics.time_s.extend([0.0, 1e-5])
k.kinematics.position_m.extend([0.0] * 6)
t = events_pb2.JobEvent(seq=5)
t.temperature.nx, t.temperature.ny = 2, 1
t.temperature.theta_m2_s2.extend([1.0, 2.0]); t.temperature.grain_count.extend([3, 4])
s = events_pb2.JobEvent(seq=6)
s.summary.penetration_depth_m = 0.01
end = events_pb2.JobEvent(seq=7)
end.state.state = events_pb2.SUCCEEDED
events += [p, k, t, s, end]
log = b"".join(_VarintBytes(e.ByteSize()) + e.SerializeToString() for e in events)
(out / "finished.log").write_bytes(log)
(out / "torn.log").write_bytes(log[:-3])
(out / "empty.log").write_bytes(b"")
PY

for harness in "${harnesses[@]}"; do
  findings=build-fuzz/findings/$harness
  mkdir -p "$findings" "build-fuzz/work/$harness"
  cp -n "$corpus/$harness"/* "build-fuzz/work/$harness/" 2>/dev/null || true
  echo "== $harness: ${seconds} s"
  nice -n 10 "build-fuzz/tests/fuzz/$harness" -max_total_time="$seconds" -print_final_stats=1 \
    -max_len=65536 -timeout=10 -rss_limit_mb=2048 -artifact_prefix="$findings/" \
    "build-fuzz/work/$harness" 2>&1 | tee "build-fuzz/$harness.log" | grep -E "^#[0-9]+ +(INITED|DONE|pulse)|stat::|ERROR|SUMMARY|Test unit written" || true
  echo "findings in $findings: $(find "$findings" -type f | wc -l)"
done
