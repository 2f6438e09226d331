#!/usr/bin/env bash
# Installs every Debian package crater needs (build, tests, plots). Safe to run again: it does
# nothing when all of them are already installed.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libeigen3-dev libgtest-dev
  libprotobuf-dev protobuf-compiler libgrpc++-dev protobuf-compiler-grpc
  libopenmpi-dev openmpi-bin libhdf5-openmpi-dev hdf5-tools
  libsqlite3-dev libssl-dev openssl
  python3-numpy python3-h5py python3-matplotlib python3-grpcio python3-protobuf
  python3-pandas  # the Python client's study tables (crater_client.study)
  python3-tqdm
  libcpp-httplib-dev libjs-chart.js            # the web dashboard (HTTP server, charts)
  chromium chromium-driver python3-selenium    # its browser test
  python3-nbconvert python3-ipykernel python3-sphinx  # the example notebook run in the tests, the API reference
  faketime                                     # py_clock_jump (a wall clock that jumps)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages already installed"
  exit 0
fi
echo "setup: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
