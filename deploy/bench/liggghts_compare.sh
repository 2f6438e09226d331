#!/usr/bin/env bash
# crater beside LIGGGHTS 3.8 (the paper's engine) on the same prepared bed, the same impact:
#   deploy/bench/liggghts_compare.sh [--spec SCENE.json] [--rayleigh-fraction F] [--bed BED.h5]
#       [--bed-cache DIR] [--height H] [--impact-point X,Z] [--neighbor bin|multi]
#       [--bin-size B] [--cleared] [--out DIR] [--solver CRATER_SOLVE]
# Defaults: deploy/scenes/paper_k3.json at rayleigh_fraction 0.25 (the validation studies'),
# the spec's drop height and impact point, `neighbor <skin> bin`. The bed is --bed, or the
# spec's bed prepared by crater-solve into --bed-cache (default out/bench/beds; ~9 min of one
# core for paper_k3). crater-solve strikes it (histories kept, as every crater run); with
# --cleared also a copy of the bed with its contact histories zeroed (how LIGGGHTS starts: its
# data file cannot carry them). LIGGGHTS runs the same number of steps at crater's time step
# from the same projectile state (bed_to_liggghts.py), and liggghts_compare.py reports δ, D_c,
# D_0, t_c, t_90, a_y,peak, V_y(t), a_y(t), wall and CPU seconds of every run, computed by the
# same code from both codes' records, and crater − LIGGGHTS. Output in --out (default
# out/bench/liggghts-<hash>). Installs Debian's liggghts when missing; builds crater-solve.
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
    --out) out="$2"; shift 2 ;;
    --solver) SOLVER="$2"; shift 2 ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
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
liggghts_help=$("$LIGGGHTS" -h || true)  # captured first: a pipe closed early fails under pipefail
liggghts_version=$(sed -n 's/^LIGGGHTS (Version \([^,]*\),.*/\1/p' <<< "$liggghts_help")
if [ ! -x "$SOLVER" ]; then
  [ "$SOLVER" = build/solver/crater-solve ] || { echo "liggghts_compare: no executable $SOLVER" >&2; exit 2; }
  echo "liggghts_compare: building crater-solve"
  [ -f build/CMakeCache.txt ] || { deploy/setup.sh; cmake -S . -B build -DCMAKE_BUILD_TYPE=Release; }
  cmake --build build -j"$(nproc)" --target crater-solve
fi
export OMP_NUM_THREADS=1

# ---- the scene and the bed --------------------------------------------------------------------------
key=$( (cat "$spec"; echo "$rayleigh $height $point ${bed:+$(sha256sum "$bed")}") | sha256sum | cut -c1-16)
work=${out:-out/bench/liggghts-$key}
mkdir -p "$work"
"$PY" deploy/bench/liggghts_compare.py spec --spec "$spec" --out "$work/spec.json" \
  --rayleigh-fraction "$rayleigh" ${height:+--height "$height"} ${point:+--impact-point "$point"}
if [ -z "$bed" ]; then
  echo "liggghts_compare: the bed of $spec (crater-solve --bed-only, cached in $cache)"
  "$SOLVER" --spec "$work/spec.json" --out "$work/bed" --bed-only --bed-cache "$cache" > "$work/bed.log"
  # The cache holds <bed hash>.h5 with <bed hash>.json; the newest description is this bed's
  # unless it was cached already, when crater-solve says so (the hash is the bed spec's).
  bed=$(ls -t "$cache"/*.h5 | head -1)
fi
[ -f "$bed" ] || { echo "liggghts_compare: no bed file $bed" >&2; exit 2; }
echo "bed: $bed"

# ---- the runs ------------------------------------------------------------------------------------------
cpu_of() {  # /usr/bin/time -f output -> user+system seconds
  awk '/^cpu/ { print $2 + $3 }' "$1"
}
run_crater() {  # $1: bed file, $2: run directory
  /usr/bin/time -f "cpu %U %S wall %e" -o "$2.time" \
    "$SOLVER" --spec "$work/spec.json" --out "$2" --bed "$1" > "$2.log" 2>&1 ||
    { echo "liggghts_compare: crater-solve failed, see $2.log" >&2; exit 1; }
}
echo "crater-solve on the bed (histories kept)"
run_crater "$bed" "$work/crater-kept"
crater_runs=(--crater "$work/crater-kept")
if [ "$cleared" -eq 1 ]; then
  "$PY" deploy/bench/liggghts_compare.py clear-histories --bed "$bed" --out "$work/bed-cleared.h5"
  echo "crater-solve on the bed with its contact histories zeroed"
  run_crater "$work/bed-cleared.h5" "$work/crater-cleared"
  crater_runs+=(--crater "$work/crater-cleared")
fi
read -r dt steps < <("$PY" -c 'import json,sys; s=json.load(open(sys.argv[1])); print(repr(s["time_step_s"]), s["steps"])' \
  "$work/crater-kept/summary.json")
"$PY" deploy/bench/bed_to_liggghts.py --bed "$bed" --spec "$work/spec.json" --out "$work/liggghts" \
  --time-step "$dt" --steps "$steps" --neighbor "$neighbor" --bin-size "$bin_size"
echo "LIGGGHTS: $steps steps"
(cd "$work/liggghts" && /usr/bin/time -f "cpu %U %S wall %e" -o time.txt \
   "$LIGGGHTS" -in in.impact -log log.liggghts -screen none -echo none) ||
  { echo "liggghts_compare: LIGGGHTS failed, see $work/liggghts/log.liggghts" >&2; exit 1; }
# LIGGGHTS' own timing is its Loop time (no set-up); the process's CPU includes reading the data.
awk '/^Loop time of/ { loop = $4 } /^cpu/ { cpu = $2 + $3; wall = $5 }
     END { printf "{\"wall_s\": %s, \"cpu_s\": %s, \"process_wall_s\": %s}\n", loop, cpu, wall }' \
  "$work/liggghts/log.liggghts" "$work/liggghts/time.txt" > "$work/liggghts/time.json"

echo
echo "machine: $(getconf _NPROCESSORS_ONLN) cores, $(lscpu | sed -n 's/^Model name:\s*//p' | head -1), load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "$liggghts_version ($LIGGGHTS), neighbor $neighbor${bin_size:+ binsize $bin_size}; crater $SOLVER; dt = $dt s, $steps steps"
"$PY" deploy/bench/liggghts_compare.py report "${crater_runs[@]}" --liggghts "$work/liggghts" \
  --bed "$bed" --json "$work/report.json"
for r in "$work"/crater-*.time; do echo "$(basename "$r" .time) process: $(cat "$r")"; done
echo "LIGGGHTS process: $(cat "$work/liggghts/time.txt")"
echo "output: $work/"
