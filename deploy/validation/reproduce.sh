#!/usr/bin/env bash
# Reproduces the paper's study (issues 17, 26): submits the study files deploy/studies/validation_*.json
# to a local craterd, waits for them, then writes docs/validation.md with its figures and tables
# under docs/validation/. Hours on 2 cores; safe to stop at any point and run again: the daemon's
# data (job store, prepared beds, finished members) persists in out/validation/data, a study is
# submitted once (its request id is its file's hash), and members lost to an interruption are
# run again. The daemon outlives this script and keeps working through the queue.
#   deploy/validation/reproduce.sh              submit, wait, write the report
#   deploy/validation/reproduce.sh --no-wait    submit, write the report from what has finished
#   deploy/validation/reproduce.sh --stop       stop the background daemon
set -euo pipefail
cd "$(dirname "$0")/../.."
state="out/validation"
mkdir -p "$state"
pidfile="$state/craterd.pid"

daemon_alive() { [ -f "$pidfile" ] && kill -0 "$(cat "$pidfile")" 2>/dev/null; }
if [ "${1:-}" = "--stop" ]; then
  daemon_alive && kill -TERM "$(cat "$pidfile")" && echo "craterd stopped"
  exit 0
fi

echo "== installing dependencies"
bash deploy/setup.sh
echo "== building"
bash deploy/build.sh crater-solve craterd crater crater_scaling

# Every member runs the same solver: the first start copies the build's, later builds (a change
# in summation order moves t_c, PHYSICS.md) do not reach a sweep under way. Delete the copy to
# take a new build, and the finished members with it (out/validation/data).
[ -x "$state/crater-solve" ] || cp build/solver/crater-solve "$state/crater-solve"
[ -f "$state/token" ] || od -An -N12 -tx1 /dev/urandom | tr -d ' \n' > "$state/token"
token="validation-$(cat "$state/token")"
if ! daemon_alive; then
  # Two single-rank members at a time: on 2 cores, two ranks of one job scale at ~93 %.
  cat > "$state/craterd.conf" <<CONF
listen_address: "127.0.0.1:0"
data_dir: "data"
solver_path: "$(pwd)/$state/crater-solve"
ranks_per_job: 1
max_concurrent_jobs: $(nproc)
solver_environment { key: "OMPI_ALLOW_RUN_AS_ROOT" value: "1" }
solver_environment { key: "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM" value: "1" }
users { name: "validation" token: "$token" max_active_jobs: 400 max_study_members: 400 max_study_grain_steps: 1e15 }
CONF
  echo "== starting craterd (log: $state/craterd.log)"
  nohup ./build/server/craterd --config "$state/craterd.conf" > "$state/craterd.log" 2>&1 &
  echo $! > "$pidfile"
  for _ in $(seq 100); do
    grep -q "^craterd: listening on port" "$state/craterd.log" && break
    daemon_alive || { cat "$state/craterd.log"; exit 1; }
    sleep 0.1
  done
fi
port=$(sed -n 's/^craterd: listening on port \([0-9]*\)$/\1/p' "$state/craterd.log" | tail -n 1)
[ -n "$port" ] || { echo "craterd did not start"; cat "$state/craterd.log"; exit 1; }
echo "== craterd on 127.0.0.1:$port (pid $(cat "$pidfile"))"

export PYTHONPATH="client/python${PYTHONPATH:+:$PYTHONPATH}"
export CRATER_SCALING_LIB="${CRATER_SCALING_LIB:-$(pwd)/build/solver/libcrater_scaling.so}"
# In the order of the verdicts that need them (the daemon's queue is first in, first out). Each
# finished member's summary and cut result file go to docs/validation/data (small, committed), and
# the report is written from there, so it can be regenerated from the repository alone.
/usr/bin/python3 deploy/validation/run_studies.py --server "127.0.0.1:$port" --token "$token" \
  --collect "$state/collected" --archive docs/validation/data "$@" \
  deploy/studies/validation_{height_packing,friction,spin,projectile,scale}.json
/usr/bin/python3 deploy/validation/report.py --collected docs/validation/data --docs docs
