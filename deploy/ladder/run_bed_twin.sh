#!/usr/bin/env bash
# The k = 1 rung's first bed made the slow way (issue 29), beside the same member on the rung's own
# fast bed, through their own local craterd, as a user would (deploy/ladder/make_studies.py):
#   deploy/studies/ladder_k1_slow_bed_twin.json  the ladder's first k = 1 member (loose, seed 1,
#     struck on the axis at 0.1 m) with the k = 3 recipe's bed numerics (0.25 T_R, calm at 10⁻⁴,
#     relaxed 0.01 s) in place of the rungs' faster ones;
#   deploy/studies/ladder_k1_fast_bed_twin.json  that member as the ladder has it (its bed is the
#     rung's, shared through out/ladder/beds).
# Its own campaign, beside the ladder's (deploy/ladder/run_ladder.sh), so that both twins run on
# one solver and need not wait behind the ladder's queue; it refuses to start while the ladder's
# daemon runs. ≈ 2–3 h of slow bed, then two impacts of ≈ 40 min (and ≈ 1 h of fast bed when
# out/ladder/beds lacks it) on 2 ranks: stop it at any point and run it again, the members resume
# from their checkpoints. Their summaries and cut results are archived in docs/performance/bed_twin/
# (committed as they finish); deploy/ladder/bed_twin.py then prints the pair and its verdicts.
#   deploy/ladder/run_bed_twin.sh [--no-wait]   start (or reattach to) the campaign
#   deploy/ladder/run_bed_twin.sh --stop        stop its background daemon
set -euo pipefail
cd "$(dirname "$0")/../.."
state="out/ladder/twin_service"
source deploy/validation/local_daemon.sh
campaign_args "$state" "$@"
install_and_build crater-solve craterd crater crater_python_client
/usr/bin/python3 deploy/ladder/make_studies.py --check
# Two campaigns at once would put 4 ranks on the 2 cores (and into each member's wall time).
if local_daemon_alive out/ladder/service; then
  echo "run_bed_twin: the ladder's craterd is running; stop it first: deploy/ladder/run_ladder.sh --stop" >&2
  exit 1
fi
start_local_daemon "$state" twin 2 1 out/ladder/beds

export PYTHONPATH="client/python${PYTHONPATH:+:$PYTHONPATH}"
/usr/bin/python3 deploy/validation/run_studies.py --server "127.0.0.1:$DAEMON_PORT" \
  --token "$DAEMON_TOKEN" --collect "$state/collected" --archive docs/performance/bed_twin \
  "${WAIT_FLAG[@]}" deploy/studies/ladder_k1_slow_bed_twin.json \
  deploy/studies/ladder_k1_fast_bed_twin.json
/usr/bin/python3 deploy/ladder/bed_twin.py
