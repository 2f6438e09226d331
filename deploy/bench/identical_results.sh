#!/usr/bin/env bash
# Results unchanged by a refactor: runs tiny on 1 and 2 ranks and small on 2 ranks (each
# preparing its own bed, so bed preparation, the bed file and migration are all exercised) and
# saves their summary.json; given a reference directory from an earlier run, compares every
# field except those that measure time (wall and CPU seconds, speeds, the compute imbalance,
# which is a ratio of per-rank seconds) and the engine version.
#   deploy/bench/identical_results.sh --save DIR [--compare REF_DIR] [--build BUILD_DIR]
#                                     [--only tiny-1,tiny-2,small-2]
# Prints one line per run and field that differs; exits 1 if any does. The binary is copied
# into DIR first, so the build tree may be rebuilt while the runs go on (small on 2 ranks takes
# several minutes).
set -euo pipefail
cd "$(dirname "$0")/../.."
save="" compare="" build=build only="tiny-1,tiny-2,small-2"
while [ $# -gt 0 ]; do
  case "$1" in
    --save) save="$2"; shift 2 ;;
    --compare) compare="$2"; shift 2 ;;
    --build) build="$2"; shift 2 ;;
    --only) only="$2"; shift 2 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
[ -n "$save" ] || { echo "--save DIR is required" >&2; exit 2; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
mkdir -p "$save"
cp "$build/solver/crater-solve" "$save/crater-solve"
git log -1 --format='%H %s' > "$save/commit.txt" 2>/dev/null || true

run() {  # run NAME SCENE RANKS
  local dir="$save/$1"
  rm -rf "$dir"
  echo "== $1: $2 on $3 rank(s)"
  mpirun -n "$3" "$save/crater-solve" --spec "deploy/scenes/$2.json" --out "$dir" > "$save/$1.log" 2>&1 ||
    { echo "   failed, see $save/$1.log" >&2; return 1; }
  cp "$dir/summary.json" "$save/$1.summary.json"
}
IFS=, read -r -a runs <<< "$only"
for name in "${runs[@]}"; do
  scene=${name%-*} ranks=${name##*-}
  run "$name" "$scene" "$ranks"
done

[ -n "$compare" ] || exit 0
/usr/bin/python3 - "$compare" "$save" "${runs[@]}" <<'EOF'
import json, sys
# Fields that measure time or name the build: they differ between any two runs.
TIMED = {"wall_seconds", "preparation_wall_seconds", "particle_steps_per_second",
         "cpu_seconds", "compute_imbalance", "engine_version"}
def flat(d, prefix=""):
    for k, v in d.items():
        if isinstance(v, dict):
            yield from flat(v, prefix + k + ".")
        else:
            yield prefix + k, v
ref_dir, new_dir, names = sys.argv[1], sys.argv[2], sys.argv[3:]
bad = 0
for name in names:
    ref = dict(flat(json.load(open(f"{ref_dir}/{name}.summary.json"))))
    new = dict(flat(json.load(open(f"{new_dir}/{name}.summary.json"))))
    fields = sorted((set(ref) | set(new)) - {k for k in set(ref) | set(new) if k.split(".")[-1] in TIMED})
    diff = [k for k in fields if ref.get(k) != new.get(k)]
    for k in diff:
        print(f"{name}: {k}: {ref.get(k)!r} -> {new.get(k)!r}")
    print(f"{name}: {len(fields) - len(diff)} of {len(fields)} fields identical")
    bad += len(diff)
sys.exit(1 if bad else 0)
EOF
