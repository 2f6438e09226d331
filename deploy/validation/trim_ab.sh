#!/usr/bin/env bash
# The trim-rule A/B (issue 27) through a local craterd, as a user would: submits
# deploy/studies/trim_rule_ab.json (six pours of the loose paper_k3 bed, each trimmed three ways:
# centres above the lowest column top, the default; whole grains above it; centres above a plane
# one mean diameter lower) and archives each finished member into docs/validation/trim_ab/data
# (small, committed as members finish), then writes the paired table and the top-layer profiles
# (deploy/validation/trim_ab.py). Safe to stop and run again: the study is submitted once and
# members lost to an interruption run again. Two jobs at a time on 1 rank each.
#   deploy/validation/trim_ab.sh [--no-wait]   run (or resume), then tabulate
#   deploy/validation/trim_ab.sh --stop        stop the background daemon (its jobs run on)
#   deploy/validation/trim_ab.sh --pause       stop it and its jobs with their checkpoints
set -euo pipefail
cd "$(dirname "$0")/../.."
state="out/trim_ab/service"
source deploy/validation/local_daemon.sh
campaign_args "$state" "$@"
[ ${#CAMPAIGN_ARGS[@]} -eq 0 ] || { echo "trim_ab: unknown arguments: ${CAMPAIGN_ARGS[*]}" >&2; exit 2; }
install_and_build crater-solve craterd crater crater_python_client
start_local_daemon "$state" trim 1 2 out/trim_ab/beds

export PYTHONPATH="client/python${PYTHONPATH:+:$PYTHONPATH}"
/usr/bin/python3 deploy/validation/run_studies.py --server "127.0.0.1:$DAEMON_PORT" \
  --token "$DAEMON_TOKEN" --collect "$state/collected" --archive docs/validation/trim_ab/data \
  "${WAIT_FLAG[@]}" deploy/studies/trim_rule_ab.json
[ ${#WAIT_FLAG[@]} -gt 0 ] && exit 0
/usr/bin/python3 deploy/validation/trim_ab.py --archive docs/validation/trim_ab/data \
  --beds out/trim_ab/beds --out docs/validation/trim_ab
