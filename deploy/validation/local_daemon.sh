# shellcheck shell=bash
# Sourced, not run: a long-lived local craterd for a campaign of studies (deploy/validation/
# reproduce.sh and trim_ab.sh, deploy/ladder/run_ladder.sh). The daemon outlives
# the script that started it and keeps working through its queue; its state (job store, prepared
# beds, finished members) stays in the campaign's directory, so a later call finds the same
# daemon, or starts it again on the same data after an interruption.
#
#   start_local_daemon STATE USER RANKS_PER_JOB CONCURRENT_JOBS [BED_CACHE]
#     sets DAEMON_PORT and DAEMON_TOKEN. USER names a new STATE's user (an existing STATE keeps
#     its own); BED_CACHE (default STATE/data/beds) may be shared with `crater-solve --bed-cache`
#     runs, whose beds the daemon's jobs then use.
#   stop_local_daemon STATE, pause_local_daemon STATE
#   campaign_args STATE "$@", install_and_build TARGET... (below)
#
# Every job of a campaign runs the same solver: the first start copies the build's into STATE,
# later builds (a change in summation order moves t_c, PHYSICS.md) do not reach a campaign under
# way. Delete STATE/crater-solve to take a new build, and the finished members with it.

local_daemon_alive() { [ -f "$1/craterd.pid" ] && kill -0 "$(cat "$1/craterd.pid")" 2>/dev/null; }

# Whether process $1 has ended: gone, or a zombie no one has reaped yet (ps stat Z, Zs, ...).
process_ended() {
  case "$(ps -o stat= -p "$1" 2>/dev/null)" in
    Z* | '') return 0 ;;
    *) return 1 ;;
  esac
}

# Stops the daemon and waits for it to exit; its running solvers go on (a later start adopts them).
stop_local_daemon() {
  local_daemon_alive "$1" || return 0
  local pid
  pid=$(cat "$1/craterd.pid")
  kill -TERM "$pid" 2>/dev/null || true
  until process_ended "$pid"; do sleep 0.2; done
  echo "craterd stopped"
}

# `pause_local_daemon STATE` frees the machine (for a benchmark, say): it stops the daemon, then
# sends SIGTERM to each running process of the campaign's solver (every rank: Open MPI gives
# each a process group of its own, and a solver of any version stops on SIGTERM), each writes
# its checkpoint and exits, and it waits until they and their mpirun have ended. The campaign's
# next start resumes them from those checkpoints, before any queued job (docs/operations.md,
# "Checkpoints"). A job stopped before its first checkpoint (the first seconds of a run, or
# checkpoints off) has none to resume from and ends FAILED at that start.
pause_local_daemon() {
  local state=$1 solver proc pid parent ended=() waited=()
  [ -f "$state/craterd.conf" ] || return 0
  stop_local_daemon "$state"
  solver=$(sed -n 's/^solver_path: "\(.*\)"$/\1/p' "$state/craterd.conf")
  [ -n "$solver" ] || { echo "pause: no solver_path in $state/craterd.conf" >&2; return 1; }
  solver=$(realpath -m "$solver")
  # The solver's processes, by the file they run (links resolved), not by a pattern.
  for proc in /proc/[0-9]*; do
    pid=${proc#/proc/}
    [ "$(readlink -f "$proc/exe" 2>/dev/null)" = "$solver" ] || continue
    process_ended "$pid" && continue
    kill -TERM "$pid" 2>/dev/null && ended+=("$pid")
    parent=$(ps -o ppid= -p "$pid" 2>/dev/null | tr -d ' ')
    case "$(ps -o comm= -p "${parent:-0}" 2>/dev/null)" in
      mpirun* | mpiexec* | orterun* | prterun*) waited+=("$parent") ;;
    esac
  done
  for pid in "${ended[@]}" "${waited[@]}"; do
    until process_ended "$pid"; do sleep 1; done
  done
  echo "paused: ${#ended[@]} solver process(es) signalled; $state resumes at its next start"
}

# A campaign script's arguments: `campaign_args STATE "$@"` stops its daemon (--stop) or pauses
# the campaign (--pause) and ends the script when the first argument is one of those; otherwise
# sets WAIT_FLAG (--no-wait when it comes first, else empty; an array, for run_studies.py) and
# CAMPAIGN_ARGS (the arguments after it).
# shellcheck disable=SC2034  # WAIT_FLAG and CAMPAIGN_ARGS are the caller's
campaign_args() {
  local state=$1
  shift
  case "${1:-}" in
    --stop)
      stop_local_daemon "$state"
      exit
      ;;
    --pause)
      pause_local_daemon "$state"
      exit
      ;;
  esac
  WAIT_FLAG=()
  if [ "${1:-}" = "--no-wait" ]; then
    WAIT_FLAG=(--no-wait)
    shift
  fi
  CAMPAIGN_ARGS=("$@")
}

# `install_and_build TARGET...`: Debian's packages (deploy/setup.sh), then the campaign's targets.
install_and_build() {
  echo "== installing dependencies"
  bash deploy/setup.sh
  echo "== building"
  bash deploy/build.sh "$@"
}

start_local_daemon() {
  local state=$1 user=$2 ranks=$3 jobs=$4 beds=${5:-}
  mkdir -p "$state"
  [ -x "$state/crater-solve" ] || cp build/solver/crater-solve "$state/crater-solve"
  [ -f "$state/token" ] || od -An -N12 -tx1 /dev/urandom | tr -d ' \n' > "$state/token"
  # The campaign keeps the user it started with (its jobs are that user's), whatever it is called now.
  [ -f "$state/user" ] || echo "$user" > "$state/user"
  user=$(cat "$state/user")
  DAEMON_TOKEN="$user-$(cat "$state/token")"
  if ! local_daemon_alive "$state"; then
    cat > "$state/craterd.conf" <<CONF
listen_address: "127.0.0.1:0"
data_dir: "data"
${beds:+bed_cache_dir: \"$(realpath -m "$beds")\"}
solver_path: "$(realpath -m "$state")/crater-solve"
ranks_per_job: $ranks
max_concurrent_jobs: $jobs
# A stop's checkpoint at 10⁶ grains may wait up to 1 100 steps for its list build (≈ 100 s), and
# a paused campaign's jobs resume once per pause.
cancel_grace_seconds: 300
max_resumes: 50
solver_environment { key: "OMPI_ALLOW_RUN_AS_ROOT" value: "1" }
solver_environment { key: "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM" value: "1" }
users { name: "$user" token: "$DAEMON_TOKEN" max_active_jobs: 400 max_study_members: 400 max_study_grain_steps: 1e15 }
CONF
    echo "== starting craterd (log: $state/craterd.log)"
    # The state's real path, so that every job's paths are spelled one way (adoption after a
    # restart finds a job's solver by its --out directory).
    nohup ./build/server/craterd --config "$(realpath -m "$state")/craterd.conf" > "$state/craterd.log" 2>&1 &
    echo $! > "$state/craterd.pid"
    for _ in $(seq 100); do
      grep -q "^craterd: listening on port" "$state/craterd.log" && break
      local_daemon_alive "$state" || { cat "$state/craterd.log"; return 1; }
      sleep 0.1
    done
  fi
  DAEMON_PORT=$(sed -n 's/^craterd: listening on port \([0-9]*\)$/\1/p' "$state/craterd.log" | tail -n 1)
  [ -n "$DAEMON_PORT" ] || { echo "craterd did not start"; cat "$state/craterd.log"; return 1; }
  echo "== craterd on 127.0.0.1:$DAEMON_PORT (pid $(cat "$state/craterd.pid"))"
}
