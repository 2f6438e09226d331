#!/usr/bin/env bash
# The main job: installs what is needed, builds, starts a local craterd (loopback only, a
# demo user), submits deploy/scenes/SCENE.json through the crater CLI and shows it live,
# fetches the stored result and writes the plots under ./out/SCENE/.
#   deploy/demo.sh [SCENE]   (default: small, a few minutes; tiny takes under a minute)
set -euo pipefail
cd "$(dirname "$0")/.."
scene="${1:-small}"
echo "== installing dependencies"
bash deploy/setup.sh
echo "== building"
bash deploy/build.sh crater-solve craterd crater

out="out/${scene}" demo="out/demo"
mkdir -p "$out" "$demo"
token="demo-$(od -An -N12 -tx1 /dev/urandom | tr -d ' \n')"
# The daemon's data (job store, jobs, prepared beds) persists in out/demo/data, so a second
# demo run reuses the prepared bed.
cat > "$demo/craterd.conf" <<EOF
listen_address: "127.0.0.1:0"
data_dir: "data"
solver_path: "$(pwd)/build/solver/crater-solve"
ranks_per_job: $(nproc)
max_concurrent_jobs: 1
solver_environment { key: "OMPI_ALLOW_RUN_AS_ROOT" value: "1" }
solver_environment { key: "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM" value: "1" }
solver_environment { key: "OMPI_MCA_rmaps_base_oversubscribe" value: "1" }
users { name: "demo" token: "$token" }
dashboard { listen_address: "127.0.0.1:0" }
EOF
echo "== starting craterd (log: $demo/craterd.log)"
./build/server/craterd --config "$demo/craterd.conf" > "$demo/craterd.log" 2>&1 &
daemon=$!
trap 'kill -TERM $daemon 2>/dev/null; wait $daemon 2>/dev/null || true' EXIT
port="" web_port=""
for _ in $(seq 100); do
  port=$(sed -n 's/^craterd: listening on port \([0-9]*\)$/\1/p' "$demo/craterd.log")
  web_port=$(sed -n 's/^craterd: dashboard on port \([0-9]*\)$/\1/p' "$demo/craterd.log")
  [ -n "$port" ] && [ -n "$web_port" ] && break
  kill -0 $daemon 2>/dev/null || { cat "$demo/craterd.log"; exit 1; }
  sleep 0.1
done
[ -n "$port" ] || { echo "craterd did not start"; cat "$demo/craterd.log"; exit 1; }
export CRATER_SERVER="127.0.0.1:$port" CRATER_TOKEN="$token"
echo "== dashboard: http://127.0.0.1:$web_port/ (log in with the token $token)"

echo "== submitting deploy/scenes/${scene}.json (bed preparation, then the impact), live:"
./build/client/crater submit "deploy/scenes/${scene}.json" --watch | tee "$demo/watch.log"
job=$(head -n 1 "$demo/watch.log" | cut -d' ' -f1)
echo "== fetching the result of job $job"
./build/client/crater fetch "$job" -o "$out/result.h5"
echo "== plotting"
PYTHONPATH=client/python /usr/bin/python3 -m crater_client.plots "$out/result.h5" --out "$out"
echo "== summary"
./build/client/crater get "$job"
echo "== dashboard: http://127.0.0.1:$web_port/jobs/$job (token $token)"
# In a terminal the daemon, and so the dashboard, stays up until Enter; scripted runs end here.
if [ -t 0 ]; then
  read -r -p "craterd keeps serving the dashboard; press Enter to stop it. " _
fi
