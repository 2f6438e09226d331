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


# Which definition of an observable a table uses: the first column of each list that every run
# has (the engine's newer fields first; results written before them fall back to the older
# field, and the report says which it used). Never mixed within one table.
DEFINITIONS = {
    "crater_diameter": [
        ("crater_diameter_bounded_m", "D_c, rim searched from r_0 to min(2 r_0, 0.8 R)"),
        ("crater_diameter_m", "D_c, rim searched out to the container wall (older field)")],
    "crater_diameter_far_field": [
        ("crater_diameter_far_field_m", "D_c of the profile minus the far-field settlement (0.7–0.9 R)"),
        ("crater_diameter_bounded_m", "D_c, rim searched from r_0 to min(2 r_0, 0.8 R), initial surface"),
        ("crater_diameter_m", "D_c against the initial surface, rim searched out to the wall (older field)")],
    "packing_fraction": [("packing_fraction", "bulk φ, away from the surface")],
    "packing_fraction_surface": [
        ("packing_fraction_surface", "φ within 2 D_p below the surface under the impact point"),
        ("packing_fraction", "bulk φ (the surface φ not in these results)")],
}
PEAK_WINDOWS = {50: "peak_acceleration_50us_g", 100: "peak_acceleration_100us_g", 200: "peak_acceleration_200us_g"}


# The engine's newer summary fields. A result written before them, read through the current
# RunSummary, may carry proto3's default 0 instead of NaN: a newer field that is 0 in every run
# of a table is taken as not in those results.
NEWER_FIELDS = {"crater_diameter_bounded_m", "crater_diameter_far_field_m", "crater_diameter_zero_far_field_m",
                "surface_settlement_m", "peak_acceleration_50us_g", "peak_acceleration_100us_g",
                "peak_acceleration_200us_g", "packing_fraction_surface"}


def has_column(runs, column):
    """Every run of `runs` has `column` (a newer field all 0 counts as absent, see NEWER_FIELDS)."""
    if column not in runs or len(runs) == 0 or not bool(runs[column].notna().all()):
        return False
    return column not in NEWER_FIELDS or bool((runs[column].astype(float) != 0.0).any())


def definition(runs, quantity):
    """(column, the definition in words) of `quantity` (a DEFINITIONS key) that `runs` supports."""
    for column, words in DEFINITIONS[quantity]:
        if has_column(runs, column):
            return column, words
    column, words = DEFINITIONS[quantity][-1]
    return column, words


def peak_column(runs, window_us):
    """a_y,peak's column for a 50/100/200 µs window, or None; the 100 µs one falls back to the
    older peak_acceleration_g (its window, outputs.acceleration_window, was 100 µs)."""
    column = PEAK_WINDOWS[window_us]
    if has_column(runs, column):
        return column
    return "peak_acceleration_g" if window_us == 100 and has_column(runs, "peak_acceleration_g") else None


def censored(runs):
    """(a boolean Series: t_c is a lower bound, the rule in words). stopping_time_censored where
    the results have it, or else (older results, whose flag reads False) t_c within 0.1 % of
    the simulated time: the stop rule's max_time ended the run before V_y reached zero."""
    flag = pd.Series(False, index=runs.index)
    rules = []
    if has_column(runs, "stopping_time_censored"):
        given = runs["stopping_time_censored"]
        flag |= given.astype(str).str.lower().isin(["true", "1", "1.0"]) if given.dtype != bool else given
        rules.append("flagged by stopping_time_censored: V_y never reached zero")
    if has_column(runs, "simulated_time_s"):
        flag |= runs["stopping_time_s"] >= 0.999 * runs["simulated_time_s"]
        rules.append("t_c within 0.1 % of the simulated time, cut off by max_time (how older results are told)")
    return flag, " or ".join(rules) or "censoring not recorded in these results"


# A projectile that stops within one of its diameters of the container bottom did not strike a
# semi-infinite bed: the bottom's reaction (the grains under a penetrating sphere carry its load
# over about a diameter) sets its δ and its crater, so such a run is censored, not a
# measurement of the bed. A run whose projectile reached the bottom ends FAILED with that reason
# (run_studies.py keeps it); its δ is at least the bed's depth.
BOTTOM_CLEARANCE_DP = 1.0
BOTTOM_REACHED = "the projectile reached the container bottom"


def near_bottom(runs):
    """A boolean Series: the projectile stopped within BOTTOM_CLEARANCE_DP · D_p of the bottom."""
    if not has_column(runs, "bed_height_m"):
        return pd.Series(False, index=runs.index)
    clearance = runs["bed_height_m"] - runs["penetration_depth_m"]
    return clearance < BOTTOM_CLEARANCE_DP * runs["projectile_diameter_m"]


def bottom_reached(members):
    """The members (all states) that FAILED because the projectile reached the container bottom."""
    if not len(members) or "reason" not in members:
        return members.iloc[0:0]
    return members[(members["state"] == "FAILED") & members["reason"].fillna("").str.startswith(BOTTOM_REACHED)]


def uncensored_times(runs):
    """runs with t_c set to NaN where it is censored (a lower bound is no measurement)."""
    flag, _ = censored(runs)
    return runs.assign(stopping_time_s=runs["stopping_time_s"].where(~flag))


def point_stats(runs, keys, observables):
    """Per group of `keys`: each observable's mean over the beds (the replicas of a bed, its
    impact points, averaged first: they are not independent), sd and se over the beds, and
    ci = t·se, the 95 % half-interval with Student's t for n − 1 (NaN for one bed). n: the beds,
    n_runs: the members. NaN values (censored, not measured) are left out."""
    from verdicts import t_factor
    rows = []
    for key, group in runs.groupby(keys if len(keys) > 1 else keys[0], sort=True):
        row = dict(zip(keys, key if len(keys) > 1 else (key,)))
        row["n"], row["n_runs"] = group["seed"].nunique(), len(group)
        for name in observables:
            per_bed = group.groupby("seed")[name].mean().dropna().to_numpy(dtype=float)
            n = len(per_bed)
            sd = float(np.std(per_bed, ddof=1)) if n > 1 else math.nan
            se = sd / math.sqrt(n) if n > 1 else math.nan
            row.update({f"{name}_mean": float(np.mean(per_bed)) if n else math.nan, f"{name}_sd": sd,
                        f"{name}_se": se, f"{name}_ci": t_factor(n) * se if n > 1 else math.nan})
        rows.append(row)
    return pd.DataFrame(rows)


def packing_label(runs, settling_friction):
    """φ of the beds settled at `settling_friction`, as "φ = 0.575 ± 0.002" (mean ± sd over beds)."""
    phi = runs.loc[runs[SETTLING_FRICTION] == settling_friction].groupby("seed")["packing_fraction"].first()
    if len(phi) > 1:
        sd = phi.std(ddof=1)
        digits = 3 if sd >= 0.0005 else 4  # so a spread below 0.0005 does not print as ± 0.000
        return f"φ = {phi.mean():.{digits}f} ± {sd:.{digits}f}"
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
