"""The reproduction's collected runs (run_studies.py writes them): tables of finished members,
their statistics per point, and the projectile's time series from a member's result file."""
import dataclasses
import math
import pathlib

import numpy as np
import pandas as pd

from crater_client.plots import summary_of

HEIGHT = "projectile.drop_height"
SETTLING_FRICTION = "bed.settling_friction"
GRAVITY = 9.81
# Materials of the scaled scenes (deploy/scenes/paper_k3.json), as the paper's.
PROJECTILE_DENSITY = 7865.0
GRAIN_DENSITY = 2600.0


@dataclasses.dataclass
class Collected:
    root: pathlib.Path

    def runs(self, stem):
        """Finished members of study `stem` (one row each), H = h + δ added; empty if none yet."""
        path = self.root / f"{stem}_runs.csv"
        if not path.exists():
            return pd.DataFrame()
        table = pd.read_csv(path)
        done = table[table["state"] == "SUCCEEDED"].copy()
        if HEIGHT in done:
            done["H_m"] = done[HEIGHT] + done["penetration_depth_m"]
        return done

    def members(self, stem):
        path = self.root / f"{stem}_runs.csv"
        return pd.read_csv(path) if path.exists() else pd.DataFrame()

    def result(self, job_id):
        path = self.root / "results" / f"{job_id}.h5"
        return path if path.exists() else None


def point_stats(runs, keys, observables):
    """mean, sd, se and n of each observable per group of `keys` (se = sd/√n, NaN for n = 1)."""
    rows = []
    for key, group in runs.groupby(keys if len(keys) > 1 else keys[0], sort=True):
        row = dict(zip(keys, key if len(keys) > 1 else (key,)))
        row["n"] = len(group)
        for name in observables:
            values = group[name].to_numpy(dtype=float)
            sd = float(np.std(values, ddof=1)) if len(values) > 1 else math.nan
            row.update({f"{name}_mean": float(np.mean(values)), f"{name}_sd": sd,
                        f"{name}_se": sd / math.sqrt(len(values)) if len(values) > 1 else math.nan})
        rows.append(row)
    return pd.DataFrame(rows)


def packing_label(runs, settling_friction):
    """φ of the beds settled at `settling_friction`, as "φ = 0.575 ± 0.002" (mean ± sd over beds)."""
    phi = runs.loc[runs[SETTLING_FRICTION] == settling_friction].groupby("seed")["packing_fraction"].first()
    if len(phi) > 1:
        return f"φ = {phi.mean():.3f} ± {phi.std(ddof=1):.3f}"
    return f"φ = {phi.mean():.3f}"


def by_packing(runs):
    """(φ label, runs) per settling friction, loosest beds first."""
    for mu in sorted(runs[SETTLING_FRICTION].unique(), reverse=True):
        yield packing_label(runs, mu), runs[runs[SETTLING_FRICTION] == mu]


def with_enough_heights(runs, min_heights=3):
    """(the runs of the packings with at least `min_heights` drop heights finished, the settling
    frictions left out): a packing still under way enters no figure or fit until a power law
    in H can be fitted to it."""
    heights = runs.groupby(SETTLING_FRICTION)[HEIGHT].nunique()
    kept = heights[heights >= min_heights].index
    return runs[runs[SETTLING_FRICTION].isin(kept)], sorted(heights[heights < min_heights].index)


def loosest(runs):
    """The runs on the loosest beds (the highest settling friction), the paper's φ = 0.554 figures."""
    return runs[runs[SETTLING_FRICTION] == runs[SETTLING_FRICTION].max()]


@dataclasses.dataclass
class Series:
    """The projectile's vertical motion after touch: t (s), depth y of its bottom below the
    initial surface (m, positive down), V_y (m/s, positive up), a_y (m/s², positive up)."""
    t: np.ndarray
    depth: np.ndarray
    v: np.ndarray
    a: np.ndarray
    spin_angle: np.ndarray  # revolution angle (x, y, z) at the end (rad)
    summary: dict


def read_series(path):
    import h5py
    with h5py.File(path, "r") as f:
        p = f["observables/projectile"]
        t = p["velocity/time"][:]
        y_centre = p["position/value"][:, 1]
        radius = float(np.interp(0.0, t, y_centre))  # the bottom touches the surface y = 0 at t = 0
        summary = summary_of(f)
        return Series(t=t, depth=radius - y_centre, v=p["velocity/value"][:, 1],
                      a=p["acceleration/value"][:, 1],
                      spin_angle=np.asarray(summary.get("revolution_angle_rad", [0, 0, 0]), dtype=float),
                      summary=summary)


def first_replica(runs):
    """The member of each point struck on the axis of the first seed: one curve per point."""
    on_axis = runs[(runs["impact_x_m"].abs() < 1e-9) & (runs["impact_z_m"].abs() < 1e-9)]
    return on_axis[on_axis["seed"] == on_axis["seed"].min()] if len(on_axis) else on_axis
