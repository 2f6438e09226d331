#!/usr/bin/python3
"""The prepared beds' top layer (issue 27): the solid fraction φ and the coordination number Z
against depth below the surface, in slabs half a mean grain diameter thick, inside the central
cylinder where the projectiles strike (r < 0.4 R), for every prepared bed in --beds whose scene
matches --grains (the validation study's k = 3 beds, for one). The first milliseconds of an impact
(a_y,peak, V_y(2.5 ms)) are decided in the top few grain layers, which the bulk φ leaves out.

- φ of a slab: the exact volume of each sphere between the slab's planes (π ∫ (r² − (y − y_c)²) dy),
  summed over the grains whose centre lies in the cylinder, over the cylinder's slab volume.
- Z of a slab: the mean number of touching neighbours (centre distance < r_i + r_j) of the grains
  whose centre lies in the slab and the cylinder, the bottom and wall contacts not counted.
- Depth is from the surface y = 0 of the prepared bed (the engine puts the trimmed surface there)
  downwards, in mean grain diameters d̄.

Writes top_layer.csv (packing, bed, depth, φ, Z) and top_layer.png (mean ± 95 % interval over the
beds of each packing) into --out.

usage: deploy/validation/top_layer.py --beds out/validation/data/beds [--grains 30000]
                                      [--out docs/validation]
"""
import argparse
import json
import math
import pathlib

import h5py
import numpy as np
import pandas as pd

SLAB_D = 0.5        # slab thickness, in mean grain diameters
DEPTH_D = 12.0      # profile depth, in mean grain diameters
CYLINDER_R = 0.4    # the central cylinder, in container radii (the impact points are within 6 mm)


def sphere_slab_volume(y_c, r, low, high):
    """Volume of the spheres (centres y_c, radii r) between the planes y = low and y = high."""
    a = np.clip(low - y_c, -r, r)
    b = np.clip(high - y_c, -r, r)
    return math.pi * (r * r * (b - a) - (b ** 3 - a ** 3) / 3.0)


def coordination(position, radius):
    """Touching neighbours of each grain (centre distance below the sum of the radii)."""
    from scipy.spatial import cKDTree
    tree = cKDTree(position)
    pairs = tree.query_pairs(2.0 * radius.max(), output_type="ndarray")
    gap = np.linalg.norm(position[pairs[:, 0]] - position[pairs[:, 1]], axis=1) - radius[pairs].sum(axis=1)
    touching = pairs[gap < 0]
    return np.bincount(touching.ravel(), minlength=len(radius))


def profile(path):
    """(d̄, table of depth/d̄, φ, Z) of one prepared bed."""
    with h5py.File(path, "r") as f:
        x = f["grains/position"][()]
        r = f["grains/radius"][()]
        container_r = 0.5 * float(f["container/diameter"][()])
    d_mean = 2.0 * r.mean()
    z = coordination(x, r)
    inside = np.hypot(x[:, 0], x[:, 2]) < CYLINDER_R * container_r
    area = math.pi * (CYLINDER_R * container_r) ** 2
    rows = []
    for k in range(int(DEPTH_D / SLAB_D)):
        high, low = -k * SLAB_D * d_mean, -(k + 1) * SLAB_D * d_mean
        volume = sphere_slab_volume(x[inside, 1], r[inside], low, high).sum()
        centred = inside & (x[:, 1] <= high) & (x[:, 1] > low)
        rows.append({"depth_d": (k + 0.5) * SLAB_D, "phi": volume / (area * (high - low)),
                     "coordination": z[centred].mean() if centred.any() else math.nan})
    return d_mean, pd.DataFrame(rows)


def packing_name(scene):
    """The preparation that sets the packing: the settling friction, and the grains' own friction
    (the relaxation after the trim runs with it; the frictionless study's beds have 0)."""
    bed = scene.get("bed", {})
    settling = bed.get("settling_friction")
    grain = scene.get("coefficients", {}).get("grain_grain", {}).get("friction")
    trim = bed.get("trim_rule", "centres") + (f", {bed['trim_depth']:g} d̄ deeper" if bed.get("trim_depth") else "")
    # The trim (docs/model.md, "The trim rule") only when it is not the default, which every bed
    # prepared before the fields existed has.
    return f"μ_settling = {settling}, μ = {grain}" + ("" if trim == "centres" else f", trim {trim}")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--beds", type=pathlib.Path, required=True)
    parser.add_argument("--grains", type=int, default=30000, help="only beds with at least this many grains")
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("docs/validation"))
    args = parser.parse_args()
    tables = []
    for path in sorted(args.beds.glob("*.h5")):
        with h5py.File(path, "r") as f:
            if f["grains/radius"].shape[0] < args.grains:
                continue
            scene = json.loads(f["bed_spec_json"][()])
            bulk = float(f["packing_fraction"][()])
        d_mean, table = profile(path)
        tables.append(table.assign(bed=path.stem, packing=packing_name(scene), bulk_phi=bulk, d_mean_m=d_mean))
    data = pd.concat(tables, ignore_index=True)
    args.out.mkdir(parents=True, exist_ok=True)
    data.to_csv(args.out / "top_layer.csv", index=False, float_format="%.5g")
    figure(data, args.out / "top_layer.png")
    print(summary(data))


def over_beds(data, column):
    """Per packing and depth: mean and 95 % half-interval (Student's t) over the beds."""
    from scipy import stats
    g = data.groupby(["packing", "depth_d"])[column]
    n = g.count()
    half = stats.t.ppf(0.975, (n - 1).clip(lower=1)) * g.std(ddof=1) / np.sqrt(n)
    return pd.DataFrame({"mean": g.mean(), "ci": half, "n": n}).reset_index()


def figure(data, out):
    import matplotlib
    matplotlib.use("Agg")  # a script's own figure, no display
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.5), sharey=True)
    for ax, column, label in zip(axes, ("phi", "coordination"), ("φ (slab of d̄/2)", "Z (touching neighbours)")):
        for packing, group in over_beds(data, column).groupby("packing"):
            bulk = data[data["packing"] == packing]["bulk_phi"].mean()
            ax.errorbar(group["mean"], group["depth_d"], xerr=group["ci"], marker="o", ms=3, capsize=2,
                        label=f"{packing} (bulk φ {bulk:.3f}, {int(group['n'].max())} beds)")
        ax.set(xlabel=label)
        ax.grid(alpha=0.3)
    axes[0].set(ylabel="depth below the surface (d̄)")
    axes[0].invert_yaxis()
    axes[0].legend(fontsize=7, loc="lower left")
    fig.suptitle("The prepared beds' top layer, r < 0.4 R (the impact points); 95 % intervals over beds", fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=130)


def summary(data):
    """One line per packing: φ and Z of the top two d̄ against 4–12 d̄ below."""
    lines = []
    for packing, group in data.groupby("packing"):
        top = group[group["depth_d"] < 2.0]
        deep = group[(group["depth_d"] > 4.0)]
        lines.append(f"{packing}: top 2 d̄ φ {top['phi'].mean():.3f}, Z {top['coordination'].mean():.2f}; "
                     f"4–12 d̄ φ {deep['phi'].mean():.3f}, Z {deep['coordination'].mean():.2f}")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
