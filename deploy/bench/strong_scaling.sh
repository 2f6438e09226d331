#!/usr/bin/env bash
# Strong scaling of crater on this machine: the same settled bed on 1 and on 2 ranks, rounds
# alternating so that both see the same load, and the parallel efficiency of each phase
# (time on 1 rank / (2 × time on 2 ranks)).
#   deploy/bench/strong_scaling.sh [--spec deploy/scenes/medium.json] [--steps 1000] [--rounds 2]
set -euo pipefail
cd "$(dirname "$0")/../.."
spec=deploy/scenes/medium.json steps=1000 rounds=2
while [ $# -gt 0 ]; do
  case "$1" in
    --spec) spec="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --rounds) rounds="$2"; shift 2 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
[ -x build/solver/crater-bench ] || bash deploy/build.sh
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
mkdir -p out/bench && cd out/bench
bench=../../build/solver/crater-bench
# The first call prepares and caches the bed (on 2 ranks), later calls load it.
mpirun -n 2 "$bench" --spec "../../$spec" --steps 1 --repeat 1 > /dev/null
best() { sort -g | head -n 1; }
one_settle=() one_impact=() two_settle=() two_impact=()
for round in $(seq "$rounds"); do
  for ranks in 1 2; do
    out=$(mpirun -n "$ranks" "$bench" --spec "../../$spec" --steps "$steps" --repeat 1)
    echo "$out" | sed "s/^/[$ranks rank(s), round $round] /"
    settle=$(echo "$out" | awk '/^settling phase:/ {print $3}')
    impact=$(echo "$out" | awk '/^impact phase:/ {print $3}')
    if [ "$ranks" = 1 ]; then one_settle+=("$settle"); one_impact+=("$impact")
    else two_settle+=("$settle"); two_impact+=("$impact"); fi
  done
done
s1=$(printf '%s\n' "${one_settle[@]}" | best) s2=$(printf '%s\n' "${two_settle[@]}" | best)
i1=$(printf '%s\n' "${one_impact[@]}" | best) i2=$(printf '%s\n' "${two_impact[@]}" | best)
awk -v s1="$s1" -v s2="$s2" -v i1="$i1" -v i2="$i2" 'BEGIN {
  printf "strong scaling 1 -> 2 ranks (best of each):\n"
  printf "  settling: %.3f s -> %.3f s  speed-up %.3f  efficiency %.1f %%\n", s1, s2, s1 / s2, 50 * s1 / s2
  printf "  impact:   %.3f s -> %.3f s  speed-up %.3f  efficiency %.1f %%\n", i1, i2, i1 / i2, 50 * i1 / i2
}'
