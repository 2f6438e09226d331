#!/usr/bin/env bash
# The test command: installs what is needed, builds, and runs every test (unit, physics,
# end-to-end) through CTest.
set -euo pipefail
cd "$(dirname "$0")/.."
echo "== installing dependencies"
bash deploy/setup.sh
echo "== building"
bash deploy/build.sh
echo "== testing"
ctest --test-dir build -j"$(nproc)" --output-on-failure
