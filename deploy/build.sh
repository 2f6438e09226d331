#!/usr/bin/env bash
# Configures and builds crater (Release, warnings on) into ./build.
#   deploy/build.sh [TARGET ...]   (default: everything, tests included)
# CRATER_WERROR=1 turns every warning into an error (CI sets it: the build is kept warning-free).
set -euo pipefail
cd "$(dirname "$0")/.."
werror=OFF
[ "${CRATER_WERROR:-0}" = 1 ] && werror=ON
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DCMAKE_COMPILE_WARNING_AS_ERROR="$werror"
if [ $# -eq 0 ]; then
  cmake --build build -j"$(nproc)"
else
  for target in "$@"; do cmake --build build -j"$(nproc)" --target "$target"; done
fi
