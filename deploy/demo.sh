#!/usr/bin/env bash
# The main job: installs what is needed, builds, runs the small impact scene and writes its
# result (HDF5 + XDMF + summary.json) and plots under ./out/SCENE/.
#   deploy/demo.sh [SCENE]   (default: small; tiny takes under a minute)
set -euo pipefail
cd "$(dirname "$0")/.."
scene="${1:-small}"
echo "== installing dependencies"
bash deploy/setup.sh
echo "== building"
bash deploy/build.sh crater-solve
out="out/${scene}"
echo "== running deploy/scenes/${scene}.json (bed preparation, then the impact)"
./build/solver/crater-solve --spec "deploy/scenes/${scene}.json" --out "${out}" --bed-cache out/beds
echo "== plotting"
PYTHONPATH=client/python /usr/bin/python3 -m crater_client.plots "${out}/result.h5" --out "${out}"
echo "== summary (${out}/summary.json)"
/usr/bin/python3 - "${out}/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print(f"penetration depth delta = {1e3 * s['penetration_depth_m']:.2f} mm")
print(f"crater diameter D_c     = {1e3 * s['crater_diameter_m']:.1f} mm (D_0 = {1e3 * s['crater_diameter_zero_m']:.1f} mm)")
print(f"stopping time t_c       = {1e3 * s['stopping_time_s']:.1f} ms (t_90 = {1e3 * s['stopping_time_90_s']:.1f} ms)")
print(f"peak deceleration       = {s['peak_acceleration_g']:.1f} g, packing fraction {s['packing_fraction']:.3f}, {s['grains']} grains")
PY
