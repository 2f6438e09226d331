#!/usr/bin/env python3
"""One copy of a scene per contact sub-model form, for timing the force loops form by form
(crater-bench reads the forms from the spec's contact_law; it has no option for them, so the
binaries before and after a change read the same files).

  deploy/bench/contact_form_scenes.py SCENE.json OUT_DIR

Writes OUT_DIR/<tangential>-<rolling>.json: each tangential form with the default rolling form,
each rolling form with the default tangential form, and each form that reads
rolling_viscous_damping once more with eta_r = 0.3 (<...>-damped.json: the dashpot's path,
which computes I_r per contact). The forms are those of docs/engine.md's tables, which
tests/test_engine_contact_registry.cpp keeps equal to the registry (the first row is the
default). Prints the files written. Time them with bench_ab.py, one run per file, e.g.

  for s in OUT_DIR/*.json; do deploy/bench/bench_ab.py --spec $s --bed BED.h5 \\
      --variant before=OLD/crater-bench --variant after=NEW/crater-bench; done
"""
import argparse
import json
import re
from pathlib import Path

DOCS = Path(__file__).resolve().parents[2] / "docs" / "engine.md"
DAMPING = 0.3


def docs_table(header):
    """The rows of engine.md's table of forms: (name, row text), the default first."""
    rows, inside = [], False
    for line in DOCS.read_text().splitlines():
        if not inside:
            inside = line.startswith(f"| `{header}` |")
            continue
        if not line.startswith("|"):
            break
        if line.startswith("|---"):
            continue
        rows.append((re.search(r"`([^`]+)`", line).group(1), line))
    if not rows:
        raise SystemExit(f"no table of {header} in {DOCS}")
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scene")
    parser.add_argument("out_dir")
    args = parser.parse_args()
    base = json.loads(Path(args.scene).read_text())
    tangential = docs_table("contact_law.tangential")
    rolling = docs_table("contact_law.rolling")
    default_t, default_r = tangential[0][0], rolling[0][0]
    laws = {}
    for name, _ in tangential:
        laws[f"{name}-{default_r}"] = {"tangential": name, "rolling": default_r}
    for name, row in rolling:
        laws[f"{default_t}-{name}"] = {"tangential": default_t, "rolling": name}
        if "`rolling_viscous_damping`" in row:
            laws[f"{default_t}-{name}-damped"] = {"tangential": default_t, "rolling": name,
                                                  "rolling_viscous_damping": DAMPING}
    out = Path(args.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    for stem, law in laws.items():
        spec = dict(base, contact_law=law)
        spec["name"] = f"{base.get('name', 'scene').split(':')[0]} with contact_law {stem}"
        path = out / f"{stem}.json"
        path.write_text(json.dumps(spec, indent=2) + "\n")
        print(path)


if __name__ == "__main__":
    main()
