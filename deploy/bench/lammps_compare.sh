#!/usr/bin/env bash
# crater against LAMMPS' GRANULAR package on the same settled bed, in the same run:
#   deploy/bench/lammps_compare.sh [--steps N] [--spec SCENE.json] [--bed BED.h5] [--no-mpi]
# Runs crater-bench's settling phase and the same scene in LAMMPS (Debian's `lammps`, one MPI
# rank; then also two ranks unless --no-mpi), alternating the codes twice so that both see the
# same machine load, keeps the fastest of each and prints particle-steps per second per core and
# their ratio. The prepared bed is cached in out/bench/ (keyed by the spec file's contents);
# --bed uses a given prepared bed of that spec instead.
# How the contact models are matched: deploy/bench/README.md.
set -euo pipefail
cd "$(dirname "$0")/../.."  # repo root: every path below is relative to it

steps=2000
spec=deploy/scenes/small.json
mpi=1
given_bed=""
while [ $# -gt 0 ]; do
  case "$1" in
    --steps) steps="$2"; shift 2 ;;
    --spec) spec="$2"; shift 2 ;;
    --bed) given_bed="$2"; shift 2 ;;
    --no-mpi) mpi=0; shift ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) echo "lammps_compare: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
[ -f "$spec" ] || { echo "lammps_compare: no spec file $spec" >&2; exit 2; }

# Debian's python3 (h5py, numpy, scipy come from apt, not from any other python on PATH).
PY=/usr/bin/python3

# ---- packages: LAMMPS and the Python modules of bed_to_lammps.py --------------------------------
packages=(lammps openmpi-bin python3-h5py python3-numpy python3-scipy)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "lammps_compare: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
LMP=$(command -v lmp || command -v lmp_serial || true)
[ -n "$LMP" ] || { echo "lammps_compare: no lmp binary after installing lammps" >&2; exit 1; }
lmp_help=$("$LMP" -h)  # captured first: grep -q closing a pipe early would fail under pipefail
grep -qw GRANULAR <<< "$lmp_help" || { echo "lammps_compare: $LMP lacks the GRANULAR package" >&2; exit 1; }
lammps_version=$(sed -n 's/^Large-scale Atomic\/Molecular Massively Parallel Simulator - //p' <<< "$lmp_help")

# ---- crater-bench -------------------------------------------------------------------------------
BENCH=build/solver/crater-bench
if [ ! -x "$BENCH" ]; then
  echo "lammps_compare: building crater-bench"
  if [ ! -f build/CMakeCache.txt ]; then
    deploy/setup.sh
    cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
  fi
  cmake --build build -j"$(nproc)" --target crater-bench
fi

# One thread per rank everywhere: we compare per-core speed.
export OMP_NUM_THREADS=1
if [ "$(id -u)" -eq 0 ]; then  # Open MPI refuses root without these
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fi

# ---- the bed (cached) and its LAMMPS twin -------------------------------------------------------
cache=out/bench
if [ -n "$given_bed" ]; then
  [ -f "$given_bed" ] || { echo "lammps_compare: no bed file $given_bed" >&2; exit 2; }
  bed="$given_bed"
  key=$(sha256sum "$bed" | cut -c1-16)
else
  key=$(sha256sum "$spec" | cut -c1-16)
  bed="$cache/bed-$key.h5"
fi
work="$cache/lammps-$key"
mkdir -p "$work"
if [ ! -f "$bed" ]; then
  # crater-bench prepares a missing --bed and saves it there (~2.5 min for small.json); one
  # step only, so that the timed rounds below all start from the same saved bed.
  echo "lammps_compare: preparing the bed of $spec into $bed"
  "$BENCH" --spec "$spec" --steps 1 --repeat 1 --bed "$bed" > "$work/prepare.log"
fi
# Cheap (< 1 s), so always redone: the LAMMPS files can never be stale.
"$PY" deploy/bench/bed_to_lammps.py convert --bed "$bed" --spec "$spec" --out "$work"

echo "machine: $(getconf _NPROCESSORS_ONLN) cores, $(sed -n 's/^model name\s*: //p' /proc/cpuinfo | head -1), load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "LAMMPS $lammps_version ($LMP); crater $BENCH; $steps steps"

# ---- timed runs ---------------------------------------------------------------------------------
run_crater() {  # $1: log file. crater-bench times the settling and then the impact phase.
  if ! "$BENCH" --spec "$spec" --steps "$steps" --repeat 1 --bed "$bed" > "$1"; then
    echo "lammps_compare: crater-bench failed (its message is above; output in $1)" >&2
    exit 1
  fi
}
run_lammps() {  # $1: ranks, $2: log name (inside $work); the final state goes to final-<ranks>rank.dump
  local launcher=()
  [ "$1" -gt 1 ] && launcher=(mpirun -np "$1")
  (cd "$work" && "${launcher[@]}" "$LMP" -in in.settle -var steps "$steps" -var dump "final-$1rank.dump" \
     -log "$2" -screen none -echo none)
}
lammps_seconds() {  # "Loop time of X on P procs for N steps with M atoms" -> X
  sed -n 's/^Loop time of \([0-9.e+-]*\) on .*/\1/p' "$1"
}

crater_logs=() lammps_logs=() mpi_logs=()
for round in 1 2; do
  echo "round $round: crater"
  run_crater "$work/crater-$round.log"; crater_logs+=("$work/crater-$round.log")
  echo "round $round: LAMMPS, 1 rank"
  run_lammps 1 "lammps-1rank-$round.log"; lammps_logs+=("$work/lammps-1rank-$round.log")
  if [ "$mpi" -eq 1 ]; then
    echo "round $round: LAMMPS, 2 ranks"
    if run_lammps 2 "lammps-2rank-$round.log"; then
      mpi_logs+=("$work/lammps-2rank-$round.log")
    else
      echo "  (mpirun -np 2 failed; see $work/lammps-2rank-$round.log)"; mpi=0
    fi
  fi
done

# ---- table ----------------------------------------------------------------------------------------
grains=$(sed -n 's/^bed: \([0-9]*\) grains.*/\1/p' "${crater_logs[0]}")
best() { sort -g | head -1; }  # the fastest round is the least disturbed one
crater_settle=$(for f in "${crater_logs[@]}"; do sed -n 's/^settling phase: *\([0-9.]*\) s.*/\1/p' "$f"; done | best)
crater_impact=$(for f in "${crater_logs[@]}"; do sed -n 's/^impact phase: *\([0-9.]*\) s.*/\1/p' "$f"; done | best)
lammps_1=$(for f in "${lammps_logs[@]}"; do lammps_seconds "$f"; done | best)
lammps_atoms=$(sed -n 's/^Loop time of .* with \([0-9]*\) atoms/\1/p' "${lammps_logs[0]}")

echo
printf '%-28s %7s %6s %9s %22s\n' code grains steps seconds "particle-steps/s/core"
row() {  # name grains seconds cores
  awk -v n="$1" -v g="$2" -v s="$3" -v c="$4" -v N="$steps" \
    'BEGIN { printf "%-28s %7d %6d %9.3f %22.3g\n", n, g, N, s, g * N / (s * c) }'
}
row "crater (settling phase)" "$grains" "$crater_settle" 1
row "LAMMPS granular, 1 rank" "$lammps_atoms" "$lammps_1" 1
if [ "$mpi" -eq 1 ] && [ ${#mpi_logs[@]} -gt 0 ]; then
  lammps_2=$(for f in "${mpi_logs[@]}"; do lammps_seconds "$f"; done | best)
  row "LAMMPS granular, 2 ranks" "$lammps_atoms" "$lammps_2" 2
fi
awk -v a="$crater_settle" -v b="$lammps_1" -v g="$grains" -v m="$lammps_atoms" \
  'BEGIN { printf "crater / LAMMPS (1 core each): %.2f\n", (g / a) / (m / b) }'
if [ -n "${lammps_2:-}" ]; then
  awk -v a="$crater_settle" -v b="$lammps_2" -v g="$grains" -v m="$lammps_atoms" \
    'BEGIN { printf "crater on 1 core / LAMMPS on 2 ranks (wall clock): %.2f\n", (g / a) / (m / b) }'
fi
awk -v s="$crater_impact" -v g="$grains" -v N="$steps" \
  'BEGIN { printf "crater impact phase (no LAMMPS counterpart): %.3f s, %.3g particle-steps/s/core\n", s, g * N / s }'

# ---- same scene? ----------------------------------------------------------------------------------
echo
echo "sanity (LAMMPS' last 1-rank run against the crater bed it started from):"
"$PY" deploy/bench/bed_to_lammps.py check --out "$work" --dump final-1rank.dump
awk '/^ *Step /{getline a; getline b; print "  LAMMPS thermo (step, atoms, KE, rotational KE, max speed, COM height):"; print "   " a; print "   " b}' "${lammps_logs[-1]}"
echo "logs: $work/"
