#!/usr/bin/env bash
# The test command: installs what is needed, builds, starts a single-node Slurm cluster for the
# Slurm launcher's tests (deploy/slurm/start_cluster.sh), runs every test (unit, physics,
# end-to-end, both launchers) through CTest, and stops the cluster's daemons again, also when
# something fails.
set -euo pipefail
cd "$(dirname "$0")/.."
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "== installing dependencies"
bash deploy/setup.sh
echo "== building"
bash deploy/build.sh
echo "== starting a Slurm cluster"
slurm_state=$(mktemp -d "${TMPDIR:-/tmp}/crater-slurm-XXXXXX")
stop_cluster() { $SUDO bash deploy/slurm/stop_cluster.sh "$slurm_state"; }
trap stop_cluster EXIT
$SUDO bash deploy/slurm/start_cluster.sh "$slurm_state"
# The Slurm tests must run here, not skip.
export SLURM_CONF="$slurm_state/slurm.conf" CRATER_REQUIRE_SLURM=1
echo "== testing"
ctest --test-dir build -j"$(nproc)" --output-on-failure
