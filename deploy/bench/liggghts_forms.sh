#!/usr/bin/env bash
# The other rolling forms beside LIGGGHTS on the validation study's loose beds (issue 27): for each
# form, three beds settled with it (the second study's loose recipe, deploy/studies/
# validation_height_packing.json's base at settling friction 0.6, seeds 1-3, with the form's
# contact_law block), then deploy/bench/liggghts_pairs.py on them (each bed struck on the axis and
# 6 mm off it at h = 0.1 and 1 m, crater with the histories kept and cleared against LIGGGHTS),
# its rows into docs/model/liggghts_pairs_<form>.csv. Resumes: a prepared bed and a finished case
# are not run again. About 45 min of the 2 cores per form.
#   deploy/bench/liggghts_forms.sh [FORM ...] [-- PAIRS_OPTION ...]
# FORM: epsd or none (default: both); options after -- go to liggghts_pairs.py (e.g.
# --liggghts-every-step --points 0,0, or --rerun-crater).
set -euo pipefail
cd "$(dirname "$0")/../.."
forms=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do forms+=("$1"); shift; done
[ $# -gt 0 ] && shift  # the --
pairs_options=("$@")
[ ${#forms[@]} -gt 0 ] || forms=(epsd none)
work=out/bench/liggghts_forms
mkdir -p "$work"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
for form in "${forms[@]}"; do
  beds=()
  for seed in 1 2 3; do
    spec="$work/loose_${form}_seed${seed}.json"
    /usr/bin/python3 - "$form" "$seed" "$spec" <<'PY'
import json, sys
form, seed, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
laws = {"epsd": {"rolling": "epsd", "rolling_viscous_damping": 0.3}, "none": {"rolling": "none"}}
if form not in laws:
    sys.exit(f"liggghts_forms: unknown form {form!r} (epsd or none)")
scene = json.load(open("deploy/studies/validation_height_packing.json"))["base"]
scene["bed"].update({"settling_friction": 0.6, "seed": seed})
scene["contact_law"] = laws[form]
json.dump(scene, open(out, "w"), indent=1)
PY
    bed="$work/bed_${form}_seed${seed}"
    if [ ! -f "$bed/bed.h5" ]; then
      echo "== preparing the $form bed of seed $seed"
      mpirun --oversubscribe -np 2 build/solver/crater-solve --spec "$spec" --out "$bed" --bed-only \
        > "$bed.log" 2>&1 || { echo "liggghts_forms: the bed failed, see $bed.log" >&2; exit 1; }
    fi
    # liggghts_pairs.py names a case by its bed file's name: one name per form and seed.
    ln -sf "$(realpath "$bed/bed.h5")" "$work/${form}_seed${seed}.h5"
    beds+=("$work/${form}_seed${seed}.h5")
  done
  /usr/bin/python3 deploy/bench/liggghts_pairs.py --spec "$work/loose_${form}_seed1.json" \
    --beds "${beds[@]}" --out "$work/pairs_$form" --csv "docs/model/liggghts_pairs_$form.csv" \
    ${pairs_options[@]+"${pairs_options[@]}"}
done
