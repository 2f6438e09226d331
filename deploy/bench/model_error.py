#!/usr/bin/python3
"""Speed against accuracy (issue 6): runs a scene at its finest model and at a set of reduced
models on the same random beds, and measures each model's cost (CPU seconds of the impact) and
its error against the finest model in delta, D_c, D_0, t_c, t_90, a_y,peak and the a_y(t) curve,
with the spread between beds of the finest model as the noise floor.

Every model of a seed strikes the same prepared bed (settled once at the scene's own stiffness;
a model with other moduli relaxes it at its own first), so the errors are those of the impact
model, not of different random beds. Auto-sized models share a bed prepared the same way in the
auto-sized container.

Writes, in --docs:
  model_error.csv      one row per model: knobs, cost, speed-up, errors, biases, noise floor
  model_catalogue.csv  the rows crater-solve chooses from (model.error_bound), compiled in
  pareto.png           CPU time against error, one point per model, the Pareto front marked

usage: deploy/bench/model_error.py [--scene deploy/scenes/small.json] [--seeds 7 8 9 10 11 12]
                                   [--jobs 2] [--models NAME ...] [--out out/model_error]
                                   [--docs docs/model]
"""
import argparse
import concurrent.futures
import csv
import json
import os
import pathlib
import statistics
import subprocess
import sys

import numpy as np

# name → (stiffness_scale, rayleigh_fraction, quiescence (None or a key of QUIESCENCE), auto_size);
# a name ending in "+early-stop" ("+mild-stop") also stops when the bed's kinetic energy is below
# 1e-2 (3e-3) × K_v once the projectile rests (the scene's stop.bed_energy_ratio is 1e-3).
MODELS = {
    "finest": (1.0, 0.1, None, False),
    "dt-0.2": (1.0, 0.2, None, False),
    "dt-0.3": (1.0, 0.3, None, False),
    "quiescence-loose": (1.0, 0.1, "loose", False),
    "auto-size": (1.0, 0.1, None, True),
    "stiffness-0.3": (0.3, 0.1, None, False),
    "stiffness-0.3+dt-0.2": (0.3, 0.2, None, False),
    "stiffness-0.3+dt-0.2+auto-size": (0.3, 0.2, None, True),
    "stiffness-0.1": (0.1, 0.1, None, False),
    "stiffness-0.1+dt-0.2": (0.1, 0.2, None, False),
    "stiffness-0.03": (0.03, 0.1, None, False),
    "stiffness-0.01": (0.01, 0.1, None, False),
    "early-stop": (1.0, 0.1, None, False),
    "stiffness-0.3+dt-0.2+early-stop": (0.3, 0.2, None, False),
    "stiffness-0.1+dt-0.2+early-stop": (0.1, 0.2, None, False),
    "stiffness-0.1+dt-0.2+quiescence-loose+early-stop": (0.1, 0.2, "loose", False),
    "dt-0.2+quiescence-loose": (1.0, 0.2, "loose", False),
    "dt-0.3+quiescence-loose": (1.0, 0.3, "loose", False),
    "dt-0.3+quiescence-loose+early-stop": (1.0, 0.3, "loose", False),
    "stiffness-0.5+dt-0.3+quiescence-loose+early-stop": (0.5, 0.3, "loose", False),
    "stiffness-0.3+dt-0.3+quiescence-loose+early-stop": (0.3, 0.3, "loose", False),
    # Session 3: steps up to the Rayleigh refusal (0.5 T_R) since the collision floor is 5 steps.
    "dt-0.4": (1.0, 0.4, None, False),
    "dt-0.48": (1.0, 0.48, None, False),
    "dt-0.48+early-stop": (1.0, 0.48, None, False),
    "dt-0.48+quiescence-loose": (1.0, 0.48, "loose", False),
    "dt-0.48+quiescence-loose+early-stop": (1.0, 0.48, "loose", False),
    "stiffness-0.5+dt-0.45": (0.5, 0.45, None, False),
    "stiffness-0.5+dt-0.45+early-stop": (0.5, 0.45, None, False),
    "stiffness-0.3+dt-0.27+early-stop": (0.3, 0.27, None, False),
    "stiffness-0.3+dt-0.4+early-stop": (0.3, 0.4, None, False),
    "dt-0.48+mild-stop": (1.0, 0.48, None, False),
    "dt-0.48+quiescence-loose+mild-stop": (1.0, 0.48, "loose", False),
    # quiet_steps is counted in steps: 10 at 0.48 T_R is the quiet time of 50 at 0.1 T_R.
    "dt-0.48+quiescence-loose-10": (1.0, 0.48, "loose-10", False),
    "dt-0.48+quiescence-loose-10+mild-stop": (1.0, 0.48, "loose-10", False),
}
STOPS = {"early-stop": 1e-2, "mild-stop": 3e-3}  # name suffix → stop.bed_energy_ratio


def stop_ratio(name):
    """The bed_energy_ratio a model's name asks for, or 0 for the scene's own stop rule."""
    return next((ratio for suffix, ratio in STOPS.items() if name == suffix or name.endswith("+" + suffix)), 0.0)

# Each written out in full (the spec's defaults are 1e-3, 0.1, 50), as the catalogue records them.
QUIESCENCE = {"default": {"enabled": True, "speed_fraction": 1e-3, "force_fraction": 0.1, "quiet_steps": 50},
              "loose": {"enabled": True, "speed_fraction": 1e-2, "force_fraction": 1.0, "quiet_steps": 50},
              "loose-10": {"enabled": True, "speed_fraction": 1e-2, "force_fraction": 1.0, "quiet_steps": 10}}
QUIESCENCE_CODE = {None: 0, "default": 1, "loose": 2, "loose-10": 3}  # the CSV's quiescence column
# (summary key, label, scale to the printed unit)
OBSERVABLES = [("penetration_depth_m", "delta_mm", 1e3), ("crater_diameter_m", "D_c_mm", 1e3),
               ("crater_diameter_zero_m", "D_0_mm", 1e3), ("stopping_time_s", "t_c_ms", 1e3),
               ("stopping_time_90_s", "t_90_ms", 1e3), ("peak_acceleration_g", "a_peak_g", 1.0)]
# The catalogue's error: the observables the issue names that are robust (t_c is not: it is the
# first zero of V_y and moves by tens of percent between runs differing in round-off).
CATALOGUE_KEYS = ["delta_mm", "D_c_mm", "a_peak_g"]
CURVE_WINDOW_S = 1e-3  # boxcar over a_y before curves are compared (contact noise is shorter)

OMPI = dict(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
            OMPI_MCA_rmaps_base_oversubscribe="1")


def model_spec(base, seed, name):
    stiffness, rayleigh, quiescence, auto_size = MODELS[name]
    spec = json.loads(json.dumps(base))
    spec["bed"]["seed"] = seed
    spec.setdefault("numerics", {})["rayleigh_fraction"] = rayleigh
    model = {"stiffness_scale": stiffness}
    if quiescence:
        model["quiescence"] = QUIESCENCE[quiescence]
    if auto_size:
        model["auto_size"] = {"enabled": True}
    spec["model"] = model
    if stop_ratio(name):
        spec.setdefault("stop", {})["bed_energy_ratio"] = stop_ratio(name)
    return spec


def solve(solver, spec, out, bed=None, bed_only=False):
    out.mkdir(parents=True, exist_ok=True)
    (out / "spec.json").write_text(json.dumps(spec, indent=1))
    cmd = [str(solver), "--spec", str(out / "spec.json"), "--out", str(out)]
    if bed:
        cmd += ["--bed", str(bed)]
    if bed_only:
        cmd += ["--bed-only"]
    with open(out / "log.txt", "w") as log:
        done = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT, env=dict(os.environ, **OMPI))
    if done.returncode != 0:  # a model can fail (too soft for the speed): recorded, not fatal
        reason = [line for line in (out / "log.txt").read_text().splitlines() if "crater-solve:" in line]
        (out / "failed.txt").write_text(reason[-1] if reason else f"exit code {done.returncode}")
        if bed_only:
            raise RuntimeError(f"bed preparation failed in {out}")


def smoothed_acceleration(result_h5):
    import h5py
    with h5py.File(result_h5, "r") as f:
        element = f["observables/projectile/acceleration"]
        t = np.asarray(element["time"][()], dtype=float)
        a = np.asarray(element["value"][()], dtype=float)[:, 1] / 9.81
    dt = np.median(np.diff(t)) if len(t) > 1 else 1.0
    width = max(1, int(round(CURVE_WINDOW_S / dt)))
    return t, np.convolve(a, np.ones(width) / width, mode="same")


def curve_error(reference, other):
    """Relative L2 distance of two smoothed a_y(t) curves over the reference's span."""
    (t_ref, a_ref), (t, a) = reference, other
    span = t_ref <= min(t_ref[-1], t[-1])
    diff = a_ref[span] - np.interp(t_ref[span], t, a)
    return float(np.linalg.norm(diff) / np.linalg.norm(a_ref[span]))


def run_all(args, root, base):
    solver = pathlib.Path(args.solver) if args.solver else root / "build/solver/crater-solve"
    out = pathlib.Path(args.out)
    pool = concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs)
    beds = {}
    for seed in args.seeds:  # shared beds, settled at the scene's own stiffness
        for sized in (False, True):
            bed_dir = out / f"bed-seed{seed}{'-auto-size' if sized else ''}"
            if (bed_dir / "bed.h5").exists() or (sized and not any(MODELS[m][3] for m in args.models)):
                continue
            spec = json.loads(json.dumps(base))
            spec["bed"]["seed"] = seed
            if sized:
                spec.setdefault("model", {})["auto_size"] = {"enabled": True}
            beds[(seed, sized)] = pool.submit(solve, solver, spec, bed_dir, None, True)
    for f in beds.values():
        f.result()
    print(f"beds ready in {out}", flush=True)
    tasks = {}
    # The costliest first (steps ∝ √stiffness / rayleigh_fraction), so that the pool ends together.
    order = sorted(args.models, key=lambda n: -MODELS[n][0] ** 0.5 / MODELS[n][1])
    for name in order:
        for seed in args.seeds:
            run_dir = out / name / f"seed{seed}"
            if (run_dir / "summary.json").exists() or (run_dir / "failed.txt").exists():
                continue
            bed = out / f"bed-seed{seed}{'-auto-size' if MODELS[name][3] else ''}" / "bed.h5"
            tasks[(name, seed)] = pool.submit(solve, solver, model_spec(base, seed, name), run_dir, bed)
    for (name, seed), f in tasks.items():
        f.result()
        print(f"  {name} seed {seed} done", flush=True)
    pool.shutdown()


def collect(args):
    """Runs by (model, seed), and the models that failed on some bed with the reason."""
    out = pathlib.Path(args.out)
    runs, failed = {}, {}
    for name in args.models:
        for seed in args.seeds:
            d = out / name / f"seed{seed}"
            if (d / "failed.txt").exists():
                failed[name] = (d / "failed.txt").read_text().strip()
                continue
            s = json.loads((d / "summary.json").read_text())
            runs[(name, seed)] = (s, smoothed_acceleration(d / "result.h5"))
    return runs, failed


def model_rows(args, runs):
    ref = {seed: runs[("finest", seed)] for seed in args.seeds}
    ref_mean = {label: statistics.mean(scale * ref[s][0][key] for s in args.seeds)
                for key, label, scale in OBSERVABLES}
    ref_cpu = statistics.mean(ref[s][0]["cpu_seconds"] for s in args.seeds)
    rows = []
    for name in args.models:
        stiffness, rayleigh, quiescence, auto_size = MODELS[name]
        row = {"name": name, "stiffness_scale": stiffness, "rayleigh_fraction": rayleigh,
               "quiescence": QUIESCENCE_CODE[quiescence], "auto_size": int(auto_size)}
        mine = [runs[(name, s)] for s in args.seeds]
        row["cpu_seconds"] = statistics.mean(m[0]["cpu_seconds"] for m in mine)
        row["wall_seconds"] = statistics.mean(m[0]["wall_seconds"] for m in mine)
        row["grains"] = statistics.mean(m[0]["grains"] for m in mine)
        row["steps"] = statistics.mean(m[0]["steps"] for m in mine)
        row["awake_fraction"] = statistics.mean(m[0]["model"]["awake_fraction"] for m in mine)
        row["speedup"] = ref_cpu / row["cpu_seconds"]
        for key, label, scale in OBSERVABLES:
            values = [scale * m[0][key] for m in mine]
            paired = [abs(scale * runs[(name, s)][0][key] - scale * ref[s][0][key]) for s in args.seeds]
            row[label] = statistics.mean(values)
            row["err_" + label] = statistics.mean(paired) / abs(ref_mean[label])
            row["bias_" + label] = (row[label] - ref_mean[label]) / abs(ref_mean[label])
            # The bias's own uncertainty: standard error of the paired differences. Runs that
            # differ only in round-off already differ by a few % (chaos), so a bias below this
            # is not resolved by the beds run.
            signed = [scale * runs[(name, s)][0][key] - scale * ref[s][0][key] for s in args.seeds]
            row["bias_se_" + label] = (statistics.stdev(signed) / len(signed) ** 0.5 / abs(ref_mean[label])
                                       if name != "finest" else 0.0)
            ref_values = [scale * ref[s][0][key] for s in args.seeds]
            row["spread_" + label] = statistics.stdev(ref_values) / abs(ref_mean[label])
        row["err_curve"] = statistics.mean(curve_error(ref[s][1], runs[(name, s)][1]) for s in args.seeds)
        row["err_max"] = max(row["err_" + k] for k in CATALOGUE_KEYS)
        row["within_spread"] = int(all(abs(row["bias_" + k]) <= row["spread_" + k] for k in ("delta_mm", "D_c_mm")))
        rows.append(row)
    # The curve's noise floor: the finest model's curves on different beds.
    pairs = [(a, b) for i, a in enumerate(args.seeds) for b in args.seeds[i + 1:]]
    floor = statistics.mean(curve_error(ref[a][1], ref[b][1]) for a, b in pairs) if pairs else float("nan")
    for row in rows:
        row["spread_curve"] = floor
    return rows


def pareto_front(rows):
    """Models no other model beats in both cost and error."""
    front = []
    for r in rows:
        dominated = any(o["cpu_seconds"] <= r["cpu_seconds"] and o["err_max"] <= r["err_max"] and
                        (o["cpu_seconds"] < r["cpu_seconds"] or o["err_max"] < r["err_max"]) for o in rows)
        if not dominated:
            front.append(r)
    return sorted(front, key=lambda r: r["cpu_seconds"])


def plot(rows, path, scene_name, seeds):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    front = pareto_front(rows)
    floor = max(rows[0]["spread_delta_mm"], rows[0]["spread_D_c_mm"])
    fig, ax = plt.subplots(figsize=(8.5, 5.5))
    eps = 1e-3  # the finest model has error 0: drawn at the left edge
    for r in rows:
        x = max(r["err_max"], eps)
        on_front = r in front
        ax.scatter([x], [r["cpu_seconds"]], s=60 if on_front else 30,
                   color="tab:red" if on_front else "tab:blue", zorder=3)
        ax.annotate(f"{r['name']} ({r['speedup']:.1f}x)", (x, r["cpu_seconds"]), fontsize=7,
                    xytext=(5, 3), textcoords="offset points")
    ax.plot([max(r["err_max"], eps) for r in front], [r["cpu_seconds"] for r in front], "--",
            color="tab:red", label="Pareto front")
    ax.axvspan(eps, floor, color="0.85", zorder=0, label=f"bed-to-bed spread of the finest model ({100 * floor:.1f} %)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("error against the finest model: max of δ, D_c, a_y,peak (relative, mean over beds)")
    ax.set_ylabel("CPU time of the impact (s, one core)")
    ax.set_title(f"{scene_name}: cost against error, {len(seeds)} beds per model")
    ax.legend(fontsize=8, loc="lower left")
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=130)


def write_outputs(args, rows, base, failed):
    docs = pathlib.Path(args.docs)
    docs.mkdir(parents=True, exist_ok=True)
    columns = list(rows[0].keys())
    with open(docs / "model_error.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    catalogue = ["name", "stiffness_scale", "rayleigh_fraction", "quiescence_speed_fraction",
                 "quiescence_force_fraction", "quiescence_quiet_steps", "auto_size", "bed_energy_ratio", "speedup", "err_max", "err_delta_mm", "err_D_c_mm",
                 "err_a_peak_g", "err_curve"]
    with open(docs / "model_catalogue.csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(catalogue)
        for r in sorted(rows, key=lambda r: r["name"] != "finest"):
            key = next(k for k, code in QUIESCENCE_CODE.items() if code == r["quiescence"])
            q = QUIESCENCE.get(key, {"speed_fraction": 0.0, "force_fraction": 0.0, "quiet_steps": 50})
            cells = dict(r, quiescence_speed_fraction=q["speed_fraction"],
                         quiescence_force_fraction=q["force_fraction"],
                         quiescence_quiet_steps=q["quiet_steps"],
                         bed_energy_ratio=stop_ratio(r["name"]))
            if r["name"] == "finest":
                cells.update(speedup=1.0, err_max=0.0)
            w.writerow([f"{cells[k]:.4g}" if isinstance(cells[k], float) else cells[k] for k in catalogue])
    with open(docs / "model_failures.txt", "w") as f:
        for name, reason in failed.items():
            f.write(f"{name}: {reason}\n")
    plot(rows, docs / "pareto.png", base.get("name", "scene").split(":")[0], args.seeds)


def report(rows):
    print("model | speed-up | CPU s | awake | " + " | ".join(f"err {k}" for k in CATALOGUE_KEYS) +
          " | err D_0 | err t_90 | err curve | bias δ | bias D_c | within spread (δ, D_c)")
    for r in rows:
        bias = " | ".join(f"{100 * r['bias_' + k]:+.1f} ± {100 * r['bias_se_' + k]:.1f} %" for k in ("delta_mm", "D_c_mm"))
        print(f"{r['name']} | {r['speedup']:.2f} | {r['cpu_seconds']:.1f} | {r['awake_fraction']:.2f} | " +
              " | ".join(f"{100 * r['err_' + k]:.1f} %" for k in CATALOGUE_KEYS) +
              f" | {100 * r['err_D_0_mm']:.1f} % | {100 * r['err_t_90_ms']:.1f} % | {100 * r['err_curve']:.1f} %"
              f" | {bias} | {'yes' if r['within_spread'] else 'no'}")
    r = rows[0]
    print("noise floor (finest model, stdev between beds / mean): " +
          ", ".join(f"{k} {100 * r['spread_' + k]:.1f} %" for _, k, _ in OBSERVABLES) +
          f", curve {100 * r['spread_curve']:.1f} %")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scene", default="deploy/scenes/small.json")
    p.add_argument("--seeds", type=int, nargs="+", default=[7, 8, 9, 10, 11, 12])
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--models", nargs="+", default=list(MODELS))
    p.add_argument("--out", default="out/model_error")
    p.add_argument("--docs", default="docs/model")
    p.add_argument("--solver", help="crater-solve to run (default: build/solver/crater-solve)")
    p.add_argument("--report-only", action="store_true", help="tabulate runs already in --out")
    args = p.parse_args()
    unknown = [m for m in args.models if m not in MODELS]
    if unknown or "finest" not in args.models:
        sys.exit(f"--models: need 'finest' and names from {sorted(MODELS)}; unknown: {unknown}")
    args.models = ["finest"] + [m for m in args.models if m != "finest"]
    root = pathlib.Path(__file__).resolve().parents[2]
    base = json.loads(pathlib.Path(args.scene).read_text())
    if not args.report_only:
        run_all(args, root, base)
    runs, failed = collect(args)
    if "finest" in failed:
        sys.exit(f"the finest model failed: {failed['finest']}")
    args.models = [m for m in args.models if m not in failed]
    rows = model_rows(args, runs)
    report(rows)
    for name, reason in failed.items():
        print(f"{name}: FAILED: {reason}")
    write_outputs(args, rows, base, failed)


if __name__ == "__main__":
    main()
