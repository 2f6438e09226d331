#!/usr/bin/env bash
# The grains' storage order, A/B on one bed (issue 29): crater-bench with --order rows and
# --order morton (solver/crater/neighbor/spatial_order.hpp), alternating round by round on each
# rank count so that both see the same machine load, then each round's rows/morton time ratio
# (> 1: Morton faster) per phase, median [min, max] over the rounds.
#   deploy/bench/spatial_order_ab.sh --spec SCENE.json --bed BED.h5 [--steps N] [--rounds R]
#       [--ranks "1 2"] [--bench CRATER_BENCH]
set -euo pipefail
cd "$(dirname "$0")/../.."
spec="" bed="" steps=200 rounds=3 ranks="1 2" BENCH=build/solver/crater-bench
while [ $# -gt 0 ]; do
  case "$1" in
    --spec) spec="$2"; shift 2 ;;
    --bed) bed="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --rounds) rounds="$2"; shift 2 ;;
    --ranks) ranks="$2"; shift 2 ;;
    --bench) BENCH="$2"; shift 2 ;;
    -h|--help) sed -n '2,8p' "$0"; exit 0 ;;
    *) echo "spatial_order_ab: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
[ -f "$spec" ] && [ -f "$bed" ] || { echo "spatial_order_ab: --spec and --bed must be files" >&2; exit 2; }
export OMP_NUM_THREADS=1 OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
work=out/bench/spatial_order_ab
mkdir -p "$work"
rm -f "$work"/*.log
echo "machine: $(getconf _NPROCESSORS_ONLN) cores, $(lscpu | sed -n 's/^Model name:\s*//p' | head -1), load $(cut -d' ' -f1-3 /proc/loadavg)"
for round in $(seq 1 "$rounds"); do
  for n in $ranks; do
    for order in rows morton; do
      launch=()
      [ "$n" -gt 1 ] && launch=(mpirun --oversubscribe -np "$n")
      "${launch[@]}" "$BENCH" --spec "$spec" --bed "$bed" --steps "$steps" --repeat 1 --order "$order" \
        > "$work/$order-$n-$round.log"
    done
  done
done
grains=$(sed -n 's/^bed: \([0-9]*\) grains.*/\1/p' "$work/rows-${ranks%% *}-1.log")
echo "bed: $grains grains, $steps steps per phase, $rounds rounds"
seconds() { sed -n "s/^$2 phase: *\([0-9.]*\) s.*/\1/p" "$1"; }
for n in $ranks; do
  for phase in settling impact; do
    ratios=$(for round in $(seq 1 "$rounds"); do
      r=$(seconds "$work/rows-$n-$round.log" "$phase"); m=$(seconds "$work/morton-$n-$round.log" "$phase")
      awk -v r="$r" -v m="$m" 'BEGIN { printf "%.3f\n", r / m }'
    done | sort -g)
    best_rows=$(for round in $(seq 1 "$rounds"); do seconds "$work/rows-$n-$round.log" "$phase"; done | sort -g | head -1)
    best_morton=$(for round in $(seq 1 "$rounds"); do seconds "$work/morton-$n-$round.log" "$phase"; done | sort -g | head -1)
    awk -v n="$n" -v p="$phase" -v g="$grains" -v s="$steps" -v r="$best_rows" -v m="$best_morton" \
      -v list="$(tr '\n' ' ' <<< "$ratios")" 'BEGIN {
        k = split(list, v, " "); med = k % 2 ? v[(k + 1) / 2] : (v[k / 2] + v[k / 2 + 1]) / 2;
        printf "%d rank(s) %-8s rows %.3g, morton %.3g particle-steps/s/core; rows/morton time %.3f [%.3f, %.3f]\n",
               n, p, g * s / (r * n), g * s / (m * n), med, v[1], v[k] }'
  done
done
echo "logs: $work/"
