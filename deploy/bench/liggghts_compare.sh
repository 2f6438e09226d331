#!/usr/bin/env bash
# crater beside LIGGGHTS 3.8 (the paper's engine) on the same prepared bed, the same impact:
#   deploy/bench/liggghts_compare.sh [--spec SCENE.json] [--rayleigh-fraction F] [--bed BED.h5]
#       [--bed-cache DIR] [--height H] [--impact-point X,Z] [--max-time T] [--cleared]
#       [--neighbor bin|multi] [--bin-size B] [--liggghts-every-step] [--jobs N] [--out DIR]
#       [--solver CRATER_SOLVE]
# Defaults: deploy/scenes/paper_k3.json at rayleigh_fraction 0.25 (the validation studies'),
# the spec's drop height and impact point, runs of T = 0.04 s, `neighbor <skin> bin`. The bed
# is --bed, or the spec's bed prepared by crater-solve once and kept in --bed-cache (default
# out/bench/beds; 3-9 min of one core for paper_k3); a --bed must have been settled with the
# spec's contact law and grain modulus (refused otherwise: crater-solve would relax it with the
# spec's law before the impact, LIGGGHTS would not). crater-solve strikes it (histories kept, as
# every crater run); with --cleared also a copy of the bed with its contact histories zeroed
# (how LIGGGHTS starts: its data file cannot carry them), with LIGGGHTS' step-0 forces for crater's
# first half kick. LIGGGHTS runs the same steps at
# crater's time step from the same projectile state (bed_to_liggghts.py); with
# --liggghts-every-step a second LIGGGHTS run builds its lists at every step, so that a parted
# pair's springs are released at once as crater's are (LIGGGHTS keeps them until its next build:
# docs/model.md, "Where the states part"; ≈ 14× LIGGGHTS' CPU time on paper_k3). liggghts_compare.py
# then reports δ, D_c, D_0, t_c, t_90, a_y,peak, V_y(t), a_y(t), wall and CPU seconds of every
# run, computed by the same code from both codes' records, and crater − LIGGGHTS. --jobs N runs
# up to N of the runs side by side. Output in --out (default out/bench/liggghts-<hash>).
# Installs Debian's liggghts when missing; builds crater-solve when missing.
set -euo pipefail
cd "$(dirname "$0")/../.."  # repo root: every path below is relative to it

spec=deploy/scenes/paper_k3.json
rayleigh=0.25
bed=""
cache=out/bench/beds
height=""
point=""
neighbor=bin
bin_size=0
cleared=0
every_step=0
max_time=0.04
jobs=1
out=""
SOLVER=build/solver/crater-solve
while [ $# -gt 0 ]; do
  case "$1" in
    --spec) spec="$2"; shift 2 ;;
    --rayleigh-fraction) rayleigh="$2"; shift 2 ;;
    --bed) bed="$2"; shift 2 ;;
    --bed-cache) cache="$2"; shift 2 ;;
    --height) height="$2"; shift 2 ;;
    --impact-point) point="$2"; shift 2 ;;
    --neighbor) neighbor="$2"; shift 2 ;;
    --bin-size) bin_size="$2"; shift 2 ;;
    --cleared) cleared=1; shift ;;
    --liggghts-every-step) every_step=1; shift ;;
    --max-time) max_time="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --solver) SOLVER="$2"; shift 2 ;;
    -h|--help) sed -n '2,22p' "$0"; exit 0 ;;
    *) echo "liggghts_compare: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
[ -f "$spec" ] || { echo "liggghts_compare: no spec file $spec" >&2; exit 2; }
PY=/usr/bin/python3  # Debian's, with apt's h5py and numpy

# ---- packages and crater-solve --------------------------------------------------------------------
packages=(liggghts python3-h5py python3-numpy)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "liggghts_compare: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
LIGGGHTS=$(command -v liggghts || true)
[ -n "$LIGGGHTS" ] || { echo "liggghts_compare: no liggghts binary after installing liggghts" >&2; exit 1; }
liggghts_help=$("$LIGGGHTS" -log none -h || true)  # captured first (pipefail); -log none: no log.liggghts here
liggghts_version=$(sed -n 's/^LIGGGHTS (Version \([^,]*\),.*/\1/p' <<< "$liggghts_help")
if [ ! -x "$SOLVER" ]; then
  [ "$SOLVER" = build/solver/crater-solve ] || { echo "liggghts_compare: no executable $SOLVER" >&2; exit 2; }
  echo "liggghts_compare: building crater-solve"
  [ -f build/CMakeCache.txt ] || { deploy/setup.sh; cmake -S . -B build -DCMAKE_BUILD_TYPE=Release; }
  cmake --build build -j"$(nproc)" --target crater-solve
fi
export OMP_NUM_THREADS=1

# ---- the scene and the bed --------------------------------------------------------------------------
key=$( (cat "$spec"; echo "$rayleigh $max_time $height $point ${bed:+$(sha256sum "$bed")}") | sha256sum | cut -c1-16)
work=${out:-out/bench/liggghts-$key}
mkdir -p "$work"
"$PY" deploy/bench/liggghts_compare.py spec --spec "$spec" --out "$work/spec.json" \
  --rayleigh-fraction "$rayleigh" --max-time "$max_time" ${height:+--height "$height"} ${point:+--impact-point "$point"}
if [ -z "$bed" ]; then
  # Keyed by what the bed depends on here (the spec file and the time step's fraction), not by
  # the impact's height or point: every impact of a scene strikes the same bed.
  bed="$cache/bed-$( (cat "$spec"; echo "$rayleigh") | sha256sum | cut -c1-16).h5"
  if [ ! -f "$bed" ]; then
    echo "liggghts_compare: preparing the bed of $spec into $bed (crater-solve --bed-only)"
    "$SOLVER" --spec "$work/spec.json" --out "$work/bed" --bed-only > "$work/bed.log"
    mkdir -p "$cache"
    mv "$work/bed/bed.h5" "$bed"
  fi
fi
[ -f "$bed" ] || { echo "liggghts_compare: no bed file $bed" >&2; exit 2; }
echo "bed: $bed"
# A --bed settled with another law or grain modulus than the spec's: crater-solve would relax it
# with the spec's law first (impact_run.cpp) and strike that bed, LIGGGHTS the file's.
"$PY" deploy/bench/liggghts_compare.py check-bed --bed "$bed" --spec "$work/spec.json"

# ---- the runs ------------------------------------------------------------------------------------------
# LIGGGHTS runs max_time / dt steps at crater's dt (the spec's Rayleigh fraction, computed as
# time_step.cpp does and checked against crater's summary below), so the three runs need not
# wait for each other: with --jobs 2 or 3 they run side by side.
read -r dt steps < <("$PY" deploy/bench/liggghts_compare.py steps --spec "$work/spec.json")
"$PY" deploy/bench/bed_to_liggghts.py --bed "$bed" --spec "$work/spec.json" --out "$work/liggghts" \
  --time-step "$dt" --steps "$steps" --neighbor "$neighbor" --bin-size "$bin_size"
if [ "$every_step" -eq 1 ]; then
  "$PY" deploy/bench/bed_to_liggghts.py --bed "$bed" --spec "$work/spec.json" \
    --out "$work/liggghts-every-step" --time-step "$dt" --steps "$steps" --neighbor "$neighbor" \
    --bin-size "$bin_size" --rebuild-every-step
fi
run_crater() {  # $1: bed file, $2: run directory
  /usr/bin/time -f "cpu %U %S wall %e" -o "$2.time" \
    "$SOLVER" --spec "$work/spec.json" --out "$2" --bed "$1" > "$2.log" 2>&1 ||
    { echo "liggghts_compare: crater-solve failed, see $2.log" >&2; return 1; }
}
run_liggghts() {  # $1: the LIGGGHTS run's directory (default $work/liggghts)
  local dir=${1:-$work/liggghts}
  # A run already made from this very input (its checksums in input.sha256) is kept: LIGGGHTS'
  # runs do not depend on crater's, so a case can be run again for crater alone.
  if [ -f "$dir/time.json" ] && (cd "$dir" && sha256sum --quiet -c input.sha256 > /dev/null 2>&1); then
    echo "liggghts_compare: keeping the LIGGGHTS run in $dir (same input)"
    return 0
  fi
  rm -f "$dir/time.json" "$dir/input.sha256"
  (cd "$dir" && /usr/bin/time -f "cpu %U %S wall %e" -o time.txt \
     "$LIGGGHTS" -in in.impact -log log.liggghts -screen none -echo none) ||
    { echo "liggghts_compare: LIGGGHTS failed, see $dir/log.liggghts" >&2; return 1; }
  # `neighbor multi` (LAMMPS' answer to mixed sizes) builds empty granular lists in 3.8: the
  # projectile then falls through the bed without a word from LIGGGHTS.
  if grep -q "^Ave neighs/atom = 0$" "$dir/log.liggghts"; then
    echo "liggghts_compare: LIGGGHTS' neighbour list is empty (neighbor $neighbor): no contacts" >&2
    return 1
  fi
  # LIGGGHTS' own timing is its Loop time (no set-up); the process's CPU includes reading the data.
  awk '/^Loop time of/ { loop = $4 } /^cpu/ { cpu = $2 + $3; wall = $5 }
       END { printf "{\"wall_s\": %s, \"cpu_s\": %s, \"process_wall_s\": %s}\n", loop, cpu, wall }' \
    "$dir/log.liggghts" "$dir/time.txt" > "$dir/time.json"
  (cd "$dir" && sha256sum in.impact impact.data > input.sha256)
}
jobs_run=()
launch() {  # run "$@" now, or in the background when --jobs allows; wait for a slot
  if [ "$jobs" -gt 1 ]; then
    "$@" & jobs_run+=($!)
    while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do sleep 1; done
  else
    "$@"
  fi
}
crater_runs=(--crater "$work/crater-kept")
echo "crater-solve on the bed (histories kept); LIGGGHTS: $steps steps of $dt s"
launch run_crater "$bed" "$work/crater-kept"
if [ "$cleared" -eq 1 ]; then
  "$PY" deploy/bench/liggghts_compare.py clear-histories --bed "$bed" --out "$work/bed-cleared.h5"
  # crater's first half kick takes a bed's stored forces as its state's; the cleared copy still
  # holds the uncleared bed's, so it gets the cleared state's, as LIGGGHTS computes them at step 0
  # (docs/model.md, "Where the states part").
  "$PY" deploy/bench/liggghts_first_steps.py "$work" --inject-into "$work/bed-cleared.h5" \
    --out "$work/start_forces"
  echo "crater-solve on the bed with its contact histories zeroed"
  launch run_crater "$work/bed-cleared.h5" "$work/crater-cleared"
  crater_runs+=(--crater "$work/crater-cleared")
fi
launch run_liggghts
liggghts_runs=(--liggghts "$work/liggghts")
if [ "$every_step" -eq 1 ]; then
  launch run_liggghts "$work/liggghts-every-step"
  liggghts_runs+=(--liggghts-every-step "$work/liggghts-every-step")
fi
for pid in "${jobs_run[@]}"; do wait "$pid" || exit 1; done

echo
echo "machine: $(getconf _NPROCESSORS_ONLN) cores, $(lscpu | sed -n 's/^Model name:\s*//p' | head -1), load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "$liggghts_version ($LIGGGHTS), neighbor $neighbor${bin_size:+ binsize $bin_size}; crater $SOLVER; dt = $dt s, $steps steps"
"$PY" deploy/bench/liggghts_compare.py report "${crater_runs[@]}" "${liggghts_runs[@]}" \
  --bed "$bed" --json "$work/report.json"
for r in "$work"/crater-*.time; do echo "$(basename "$r" .time) process: $(cat "$r")"; done
echo "LIGGGHTS process: $(cat "$work/liggghts/time.txt")"
echo "output: $work/"
