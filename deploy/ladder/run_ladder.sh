#!/usr/bin/env bash
# Runs the grain-size ladder (issue 30) through a local craterd, as a user would: submits the
# ladder's study files (deploy/ladder/make_studies.py): h = 0.1 m at every rung first (k = 2, 1.5,
# 1), then 0.01 and 1 m (the queue is first in, first out), and archives
# each finished member's summary and cut result into docs/validation/ladder/data (small,
# committed as the ladder goes, so that its report can be written from the repository alone),
# then writes docs/validation.md again with its "Scale" section.
# Days of this 2-core machine in all: safe to stop at any point and run again (studies are
# submitted once, members lost to an interruption resume from their checkpoints or run again).
# One job at a time on 2 ranks (the beds reach 10⁶ grains). The daemon's prepared beds live in
# out/ladder/beds, shared with `crater-solve --bed-cache out/ladder/beds` runs of the same scenes
# (deploy/bench/cost_vs_n.py's, for one).
#   deploy/ladder/run_ladder.sh [--no-wait] [RUNG ...]   RUNG: 2, 1.5 or 1 (default: all, in order)
#   deploy/ladder/run_ladder.sh --stop                   stop the background daemon
set -euo pipefail
cd "$(dirname "$0")/../.."
state="out/ladder/service"
source deploy/validation/local_daemon.sh
campaign_args "$state" "$@"
rungs=("${CAMPAIGN_ARGS[@]}")
[ ${#rungs[@]} -gt 0 ] || rungs=(2 1.5 1)
install_and_build crater-solve craterd crater crater_scaling crater_python_client
/usr/bin/python3 deploy/ladder/make_studies.py --check
# One campaign at a time on this machine (deploy/ladder/run_bed_twin.sh has its own daemon).
if local_daemon_alive out/ladder/twin_service; then
  echo "run_ladder: the bed twin's craterd is running; stop it first: deploy/ladder/run_bed_twin.sh --stop" >&2
  exit 1
fi
start_local_daemon "$state" ladder 2 1 out/ladder/beds

studies=()
for k in "${rungs[@]}"; do studies+=("deploy/studies/ladder_k${k}_h0.1.json"); done
for k in "${rungs[@]}"; do studies+=("deploy/studies/ladder_k${k}_h0.01_1.json"); done
export PYTHONPATH="client/python${PYTHONPATH:+:$PYTHONPATH}"
/usr/bin/python3 deploy/validation/run_studies.py --server "127.0.0.1:$DAEMON_PORT" \
  --token "$DAEMON_TOKEN" --collect "$state/collected" --archive docs/validation/ladder/data \
  "${WAIT_FLAG[@]}" "${studies[@]}"
# The report's "Scale" section, from what the ladder and the k = 3 studies have archived.
export CRATER_SCALING_LIB="${CRATER_SCALING_LIB:-$(pwd)/build/solver/libcrater_scaling.so}"
/usr/bin/python3 deploy/validation/report.py --collected docs/validation/data --docs docs \
  --ladder docs/validation/ladder/data
