#!/usr/bin/env bash
# crater against LAMMPS' GRANULAR package on the same settled bed, in the same run:
#   deploy/bench/lammps_compare.sh [--steps N] [--spec SCENE.json] [--bed BED.h5]
#       [--phase both|settle|impact] [--ranks "1 2"] [--rounds R] [--impact-point X,Z]
#       [--bench CRATER_BENCH] [--no-mpi]
# Runs crater-bench and the same scene in LAMMPS (Debian's `lammps`): the settling phase (the bed
# at rest, settling friction) and the impact phase (the projectile striking the bed at V_p, in
# LAMMPS a second atom type), on each rank count of --ranks, alternating the codes R times (2)
# so that both see the same machine load; keeps the fastest round of each and prints
# particle-steps per second per core, their ratio, the machine and crater's memory per grain.
# --impact-point X,Z (m, crater's horizontal axes) strikes off the container's axis. The prepared
# bed is cached in out/bench/ (keyed by the spec file's contents); --bed uses a given prepared bed
# of that spec instead. --bench times another crater-bench binary (default: build/'s, built if
# missing). --no-mpi is --ranks 1. How the contact models are matched:
# deploy/bench/README.md.
set -euo pipefail
cd "$(dirname "$0")/../.."  # repo root: every path below is relative to it

steps=2000
spec=deploy/scenes/small.json
ranks="1 2"
rounds=2
phase=both
point=""
given_bed=""
BENCH=build/solver/crater-bench
while [ $# -gt 0 ]; do
  case "$1" in
    --steps) steps="$2"; shift 2 ;;
    --spec) spec="$2"; shift 2 ;;
    --bed) given_bed="$2"; shift 2 ;;
    --phase) phase="$2"; shift 2 ;;
    --ranks) ranks="$2"; shift 2 ;;
    --rounds) rounds="$2"; shift 2 ;;
    --impact-point) point="$2"; shift 2 ;;
    --bench) BENCH="$2"; shift 2 ;;
    --no-mpi) ranks=1; shift ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    *) echo "lammps_compare: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
[ -f "$spec" ] || { echo "lammps_compare: no spec file $spec" >&2; exit 2; }
case "$phase" in both|settle|impact) ;; *) echo "lammps_compare: --phase both|settle|impact" >&2; exit 2 ;; esac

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
if [ ! -x "$BENCH" ]; then
  [ "$BENCH" = build/solver/crater-bench ] || { echo "lammps_compare: no executable $BENCH" >&2; exit 2; }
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
if [ -n "$point" ]; then  # the same scene struck at (X, Z): a copy of the spec with impact_point
  "$PY" - "$spec" "$point" "$work/spec-point.json" <<'PYEOF'
import json, sys
spec = json.load(open(sys.argv[1]))
x, z = (float(v) for v in sys.argv[2].split(","))
spec.setdefault("projectile", {})["impact_point"] = {"x": x, "z": z}
json.dump(spec, open(sys.argv[3], "w"), indent=1)
PYEOF
  spec="$work/spec-point.json"
fi
# crater's time step (it may be shorter than the Rayleigh fraction's for a fast projectile).
dt=$("$BENCH" --spec "$spec" --bed "$bed" --steps 1 --repeat 1 --phase settle | sed -n 's/^time step: \([0-9.e+-]*\) s.*/\1/p')
# Cheap (< 1 s), so always redone: the LAMMPS files can never be stale.
"$PY" deploy/bench/bed_to_lammps.py convert --bed "$bed" --spec "$spec" --out "$work" --time-step "$dt"

echo "machine: $(getconf _NPROCESSORS_ONLN) cores, $(lscpu | sed -n 's/^Model name:\s*//p' | head -1), load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "LAMMPS $lammps_version ($LMP); crater $BENCH; $steps steps per phase, dt = $dt s, ranks: $ranks"

# ---- timed runs ---------------------------------------------------------------------------------
launch() {  # $1: ranks, then the command
  local n="$1"; shift
  if [ "$n" -gt 1 ]; then mpirun --oversubscribe -np "$n" "$@"; else "$@"; fi
}
run_crater() {  # $1: ranks, $2: log file
  if ! launch "$1" "$BENCH" --spec "$spec" --steps "$steps" --repeat 1 --bed "$bed" --phase "$phase" > "$2"; then
    echo "lammps_compare: crater-bench failed (its message is above; output in $2)" >&2
    exit 1
  fi
}
run_lammps() {  # $1: ranks, $2: settle|impact, $3: round; log and final dump in $work
  local dump=()
  [ "$2" = settle ] && dump=(-var dump "final-$1rank.dump")
  (cd "$work" && launch "$1" "$LMP" -in "in.$2" -var steps "$steps" "${dump[@]}" \
     -log "lammps-$2-$1rank-$3.log" -screen none -echo none)
}
lammps_seconds() {  # "Loop time of X on P procs for N steps with M atoms" -> X
  sed -n 's/^Loop time of \([0-9.e+-]*\) on .*/\1/p' "$1"
}
lammps_cpu() {  # Loop time x "P% CPU use with N MPI tasks" x N: CPU seconds of all tasks
  awk '/^Loop time of/ { t = $4 } /% CPU use with/ { sub("%", "", $1); print t * $1 / 100 * $5 }' "$1"
}
lammps_phases=()
[ "$phase" != impact ] && lammps_phases+=(settle)
[ "$phase" != settle ] && lammps_phases+=(impact)

rm -f "$work"/crater-*.log "$work"/lammps-*.log  # the table reads every log of this run
for round in $(seq 1 "$rounds"); do
  for n in $ranks; do
    echo "round $round, $n rank(s): crater"
    run_crater "$n" "$work/crater-$n-$round.log"
    for ph in "${lammps_phases[@]}"; do
      echo "round $round, $n rank(s): LAMMPS $ph"
      run_lammps "$n" "$ph" "$round" || { echo "lammps_compare: LAMMPS failed, see $work/lammps-$ph-$n-$round.log" >&2; exit 1; }
    done
  done
done

# ---- table ----------------------------------------------------------------------------------------
grains=$(cat "$work"/crater-*-1.log | sed -n 's/^bed: \([0-9]*\) grains.*/\1/p' | head -1)
best() { sort -g | head -1; }  # the fastest round is the least disturbed one
crater_seconds() {  # $1: crater-bench log, $2: settling|impact -> the phase's wall seconds
  sed -n "s/^$2 phase: *\([0-9.]*\) s.*/\1/p" "$1"
}
crater_best() {  # $1: ranks, $2: settling|impact
  for f in "$work"/crater-"$1"-*.log; do crater_seconds "$f" "$2"; done | best
}
lammps_best() {  # $1: ranks, $2: settle|impact
  for f in "$work"/lammps-"$2"-"$1"rank-*.log; do lammps_seconds "$f"; done | best
}
crater_cpu_best() {  # $1: ranks, $2: settling|impact
  for f in "$work"/crater-"$1"-*.log; do sed -n "s/^$2 cpu: *\([0-9.]*\) s.*/\1/p" "$f"; done | best
}
lammps_cpu_best() {
  for f in "$work"/lammps-"$2"-"$1"rank-*.log; do lammps_cpu "$f"; done | best
}
echo
printf '%-8s %-5s %9s %9s %13s %13s %6s | %9s %9s %6s\n' phase ranks crater_s LAMMPS_s \
  "crater ps/s/c" "LAMMPS ps/s/c" ratio crater_cpu LAMMPS_cpu ratio
for ph in "${lammps_phases[@]}"; do
  name=$([ "$ph" = settle ] && echo settling || echo impact)
  for n in $ranks; do
    c=$(crater_best "$n" "$name"); l=$(lammps_best "$n" "$ph")
    cc=$(crater_cpu_best "$n" "$name"); lc=$(lammps_cpu_best "$n" "$ph")
    # LAMMPS' impact counts the projectile as an atom: per grain, it is crater's count.
    awk -v p="$ph" -v n="$n" -v c="$c" -v l="$l" -v cc="$cc" -v lc="$lc" -v g="$grains" -v N="$steps" \
      'BEGIN { a = g * N / (c * n); b = g * N / (l * n);
               printf "%-8s %-5d %9.3f %9.3f %13.3g %13.3g %6.2f | %9.3f %9.3f %6.2f\n",
                      p, n, c, l, a, b, a / b, cc, lc, lc / cc }'
  done
done
echo "(particle-steps per second per core of the bed's $grains grains, wall clock, fastest round;"
echo " ratio = crater / LAMMPS. Right: CPU seconds summed over the ranks and their ratio, steadier"
echo " on a shared machine; with several ranks they include MPI's busy waiting.)"
# Paired by round: each round's LAMMPS time over crater's run just before it. On a machine whose
# speed drifts between rounds (a shared VM), the median of these is steadier than best over best.
echo
echo "paired by round (LAMMPS wall s / crater wall s of the same round): median [min, max] over $rounds round(s)"
for ph in "${lammps_phases[@]}"; do
  name=$([ "$ph" = settle ] && echo settling || echo impact)
  for n in $ranks; do
    ratios=$(for round in $(seq 1 "$rounds"); do
      c=$(crater_seconds "$work/crater-$n-$round.log" "$name")
      l=$(lammps_seconds "$work/lammps-$ph-${n}rank-$round.log")
      awk -v c="$c" -v l="$l" 'BEGIN { printf "%.3f\n", l / c }'
    done | sort -g)
    printf '%-8s %-5d %s  (rounds: %s)\n' "$ph" "$n" \
      "$(awk '{ v[NR] = $1 } END { m = NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2;
                              printf "%.2f [%.2f, %.2f]", m, v[1], v[NR] }' <<< "$ratios")" \
      "$(tr '\n' ' ' <<< "$ratios" | sed 's/ $//')"
  done
done
for n in $ranks; do
  f="$work/crater-$n-1.log"
  echo "crater, $n rank(s): $(sed -n 's/^impact memory: //p' "$f" | head -1)$(sed -n 's/^impact balance (max\/mean over ranks): \(.*\)/; balance (max\/mean over ranks) \1/p' "$f")"
done

# ---- same scene? ----------------------------------------------------------------------------------
if [ "$phase" != impact ]; then
  echo
  echo "sanity (LAMMPS' last 1-rank settling run against the crater bed it started from):"
  "$PY" deploy/bench/bed_to_lammps.py check --out "$work" --dump final-1rank.dump
  awk '/^ *Step /{getline a; getline b; print "  LAMMPS thermo (step, atoms, KE, rotational KE, max speed, COM height):"; print "   " a; print "   " b}' "$work/lammps-settle-1rank-$rounds.log"
fi
if [ "$phase" != settle ]; then
  first=$(echo $ranks | cut -d' ' -f1)
  echo "impact, the projectile after $steps steps on $first rank(s):"
  echo "  crater $(sed -n 's/^impact projectile: //p' "$work/crater-$first-$rounds.log")"
  awk '/^ *Step /{getline a; getline b; split(b, f); print "  LAMMPS v_z = " f[5] " m/s (LAMMPS z is crater y)"}' \
    "$work/lammps-impact-${first}rank-$rounds.log"
fi
echo "logs: $work/"
