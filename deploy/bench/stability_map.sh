#!/usr/bin/env bash
# The stability map of docs/stability.md: builds crater-stability-map if needed, sweeps the time
# step against stiffness and impact speed (about half a minute on one core), and plots it.
#   deploy/bench/stability_map.sh [--quick]
# Writes docs/figures/stability_map.csv, stability_map.png and stability_collapse.png
# (--quick: a coarse grid, into out/stability/ instead, for a look without touching the docs).
set -euo pipefail
cd "$(dirname "$0")/../.."
dir=docs/figures quick=()
if [ "${1:-}" = "--quick" ]; then dir=out/stability quick=(--quick); fi
if [ -d build ]; then
  cmake --build build --target crater-stability-map -j2
else
  bash deploy/build.sh crater-stability-map
fi
mkdir -p "$dir"
build/solver/crater-stability-map "${quick[@]}" --out "$dir/stability_map.csv"
/usr/bin/python3 deploy/bench/stability_map.py "$dir/stability_map.csv" \
  --map "$dir/stability_map.png" --collapse "$dir/stability_collapse.png"
