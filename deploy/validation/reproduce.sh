#!/usr/bin/env bash
# Reproduces the paper's study (issues 17, 26): submits the study files deploy/studies/validation_*.json
# to a local craterd, waits for them, then writes docs/validation.md with its figures and tables
# under docs/validation/. Hours on 2 cores; safe to stop at any point and run again: the daemon's
# data (job store, prepared beds, finished members) persists in out/validation/data, a study is
# submitted once (its request id is its file's hash), and members lost to an interruption are
# run again. The daemon outlives this script and keeps working through the queue.
#   deploy/validation/reproduce.sh              submit, wait, write the report
#   deploy/validation/reproduce.sh --no-wait    submit, write the report from what has finished
#   deploy/validation/reproduce.sh --stop       stop the background daemon (its jobs run on)
#   deploy/validation/reproduce.sh --pause      stop it and its jobs with their checkpoints
# CRATER_STUDY_JOBS=1 runs one member at a time (default: one per core), e.g. to leave a core
# for other work; it takes effect when the daemon (re)starts.
set -euo pipefail
cd "$(dirname "$0")/../.."
state="out/validation"
mkdir -p "$state"
source deploy/validation/local_daemon.sh
campaign_args "$state" "$@"
[ ${#CAMPAIGN_ARGS[@]} -eq 0 ] || { echo "reproduce: unknown arguments: ${CAMPAIGN_ARGS[*]}" >&2; exit 2; }
install_and_build crater-solve craterd crater crater_scaling crater_python_client

# Two single-rank members at a time: on 2 cores, two ranks of one job scale at ~93 %.
start_local_daemon "$state" validation 1 "${CRATER_STUDY_JOBS:-$(nproc)}"
port=$DAEMON_PORT token=$DAEMON_TOKEN

export PYTHONPATH="client/python${PYTHONPATH:+:$PYTHONPATH}"
export CRATER_SCALING_LIB="${CRATER_SCALING_LIB:-$(pwd)/build/solver/libcrater_scaling.so}"
# In the order of the verdicts that need them (the daemon's queue is first in, first out). Each
# finished member's summary and cut result file go to docs/validation/data (small, committed), and
# the report is written from there, so it can be regenerated from the repository alone.
/usr/bin/python3 deploy/validation/run_studies.py --server "127.0.0.1:$port" --token "$token" \
  --collect "$state/collected" --archive docs/validation/data "${WAIT_FLAG[@]}" \
  deploy/studies/validation_{height_packing,friction,spin,projectile,scale}.json
/usr/bin/python3 deploy/validation/report.py --collected docs/validation/data --docs docs \
  --ladder docs/validation/ladder/data
