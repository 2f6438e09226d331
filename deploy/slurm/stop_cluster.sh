#!/usr/bin/env bash
# Stops the daemons deploy/slurm/start_cluster.sh STATE_DIR started (and only those), by the
# pids they recorded, then removes STATE_DIR unless KEEP_SLURM_STATE=1.
#   deploy/slurm/stop_cluster.sh STATE_DIR
set -uo pipefail
state=${1:?usage: stop_cluster.sh STATE_DIR}
[ -f "$state/started" ] || { echo "stop_cluster: nothing started from $state"; exit 0; }

# Sends SIGTERM to the pid in the file and waits up to 10 s, then SIGKILL.
stop_pid_file() {
  local name=$1 file=$2 pid
  [ -f "$file" ] || { echo "stop_cluster: no pid file for $name"; return; }
  pid=$(cat "$file")
  kill -TERM "$pid" 2>/dev/null || return
  for _ in $(seq 100); do
    kill -0 "$pid" 2>/dev/null || { echo "stop_cluster: $name ($pid) stopped"; return; }
    sleep 0.1
  done
  kill -KILL "$pid" 2>/dev/null
  echo "stop_cluster: $name ($pid) killed"
}

# Jobs first, so that no solver outlives the cluster.
if grep -qx slurmctld "$state/started"; then
  SLURM_CONF="$state/slurm.conf" scancel --user="$(id -un)" 2>/dev/null || true
fi
grep -qx slurmd "$state/started" && stop_pid_file slurmd "$state/slurmd.pid"
grep -qx slurmctld "$state/started" && stop_pid_file slurmctld "$state/slurmctld.pid"
grep -qx munged "$state/started" && stop_pid_file munged /run/munge/munged.pid
rm -f "$state/started"
[ "${KEEP_SLURM_STATE:-0}" = 1 ] || rm -rf "$state"
