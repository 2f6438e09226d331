#!/usr/bin/env bash
# Runs one rung of the grain-size ladder (issue 30) through its own local craterd, as a user would:
# submits the rung's study files (deploy/ladder/make_studies.py), h = 0.1 m first, then 0.01 and
# 1 m (the queue is first in, first out), archives each finished member's summary and cut result
# into docs/validation/ladder/data (small, committed as the ladder goes, so that its report can be
# written from the repository alone), then writes docs/validation.md again with its "Scale"
# section. The rung k = 1 first runs its first member's bed made the slow way (issue 29,
# deploy/studies/ladder_k1_slow_bed_twin.json, archived in docs/performance/bed_twin), whose pair
# is the rung's own first member; deploy/ladder/bed_twin.py then prints the two and the verdicts.
#
# One campaign per rung (its own daemon, state and solver copy, out/ladder/k<RUNG>_service): every
# member of a rung runs one solver, the build's when the campaign started (local_daemon.sh), and
# rungs may differ (decisions.md, session 22: k = 1.5 kept 0.2.0). One campaign at a time, one job
# at a time on 2 ranks (the beds reach 10⁶ grains): it refuses to start while another rung's daemon
# runs. Hours to days of this 2-core machine per rung: safe to stop at any point and run again
# (studies are submitted once, members lost to an interruption resume from their checkpoints or
# run again). The prepared beds live in out/ladder/beds, shared by the rungs' daemons and with
# `crater-solve --bed-cache out/ladder/beds` runs of the same scenes (deploy/bench/cost_vs_n.py's).
#   deploy/ladder/run_ladder.sh [--no-wait] RUNG   RUNG: 2, 1.5 or 1
#   deploy/ladder/run_ladder.sh --stop RUNG        stop that rung's background daemon (its job runs on)
#   deploy/ladder/run_ladder.sh --pause RUNG       stop it and its job, with a checkpoint, to free the
#                                                  machine; the next run resumes the job
set -euo pipefail
cd "$(dirname "$0")/../.."
rung="${*: -1}"
case "$rung" in
  2 | 1.5 | 1) ;;
  *)
    echo "usage: deploy/ladder/run_ladder.sh [--no-wait | --stop | --pause] RUNG   (RUNG: 2, 1.5 or 1)" >&2
    exit 2
    ;;
esac
state="out/ladder/k${rung}_service"
source deploy/validation/local_daemon.sh
campaign_args "$state" "$@"

install_and_build crater-solve craterd crater crater_scaling crater_python_client
/usr/bin/python3 deploy/ladder/make_studies.py --check
for other in out/ladder/k*_service; do
  [ "$(realpath -m "$other")" = "$(realpath -m "$state")" ] && continue
  if local_daemon_alive "$other"; then
    other_rung=${other#out/ladder/k}
    echo "run_ladder: $other's craterd is running; stop it first: deploy/ladder/run_ladder.sh --stop ${other_rung%_service}" >&2
    exit 1
  fi
done
start_local_daemon "$state" ladder 2 1 out/ladder/beds

export PYTHONPATH="client/python${PYTHONPATH:+:$PYTHONPATH}"
submit() {
  /usr/bin/python3 deploy/validation/run_studies.py --server "127.0.0.1:$DAEMON_PORT" \
    --token "$DAEMON_TOKEN" --collect "$state/collected" "$@"
}
twin=(--archive docs/performance/bed_twin --no-wait deploy/studies/ladder_k1_slow_bed_twin.json)
# The twin is submitted first (so it runs first) and collected again once the rung has finished.
[ "$rung" = 1 ] && submit "${twin[@]}"
submit --archive docs/validation/ladder/data "${WAIT_FLAG[@]}" \
  "deploy/studies/ladder_k${rung}_h0.1.json" "deploy/studies/ladder_k${rung}_h0.01_1.json"
if [ "$rung" = 1 ]; then
  submit "${twin[@]}"
  /usr/bin/python3 deploy/ladder/bed_twin.py
fi
# The report's "Scale" section, from what the ladder and the k = 3 studies have archived.
export CRATER_SCALING_LIB="${CRATER_SCALING_LIB:-$(pwd)/build/solver/libcrater_scaling.so}"
/usr/bin/python3 deploy/validation/report.py --collected docs/validation/data --docs docs \
  --ladder docs/validation/ladder/data
