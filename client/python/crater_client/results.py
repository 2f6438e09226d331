"""A result file (result.h5, H5MD) as numpy arrays and pandas tables, without h5py by hand.

    from crater_client.results import read_result
    r = read_result("result.h5")        # a path (or an open h5py.File)
    r.summary["penetration_depth_m"]     # summary.json's fields
    r.kinematics                         # pandas DataFrame: t_s, depth_m, x_m ... a_y_g, one row per sample
    r.temperature.theta[k]               # θ slice k (ny × nx, m²/s²) at r.temperature.time_s[k]
    r.height_change.change_m             # final − initial surface height (nz × nx, m; NaN: no grain)
    r.profile                            # DataFrame: radius_m, height_change_m (azimuthal mean)
    r.grains(-1)                         # DataFrame of the last frame's grains: id, radius_m, x_m ...

Every length is in metres and every time in seconds, as in the file (the plots show mm and ms).
Everything but the grains is read when read_result is called; grains(frame) reads one frame
from the file again (the frames are most of a file).
"""
import contextlib
import json
import os
from dataclasses import dataclass
from typing import List

import h5py
import numpy as np

from .plots import DEFAULT_GRAVITY, summary_of

__all__ = ["Result", "TemperatureSlices", "HeightChange", "read_result"]


@dataclass
class TemperatureSlices:
    """Granular temperature on the vertical x–y plane through the projectile axis.
    theta[k, j, i] is cell (i along x, j along y) at time_s[k]; x_m and y_m are the cells'
    centres; grain_count the grains each cell averaged (θ is 0 in empty cells)."""
    time_s: np.ndarray
    theta: np.ndarray
    grain_count: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    plane_z_m: float

    @property
    def extent_m(self):
        """(left, right, bottom, top) of the cells' edges, for matplotlib's imshow(extent=...)."""
        half = 0.5 * (self.x_m[1] - self.x_m[0]) if len(self.x_m) > 1 else 0.0
        return (self.x_m[0] - half, self.x_m[-1] + half, self.y_m[0] - half, self.y_m[-1] + half)


@dataclass
class HeightChange:
    """The free surface's height change seen from above: change_m[j, i] = final − initial height
    of column cell (i along x, j along z), NaN where a cell holds no grain; x_m and z_m are the
    cells' centres."""
    x_m: np.ndarray
    z_m: np.ndarray
    initial_m: np.ndarray
    final_m: np.ndarray

    @property
    def change_m(self) -> np.ndarray:
        return self.final_m - self.initial_m


@dataclass
class Result:
    """One impact's result, read from its result.h5 (see read_result)."""
    summary: dict
    spec: dict
    kinematics: "object"  # pandas.DataFrame
    temperature: TemperatureSlices
    height_change: HeightChange
    profile: "object"  # pandas.DataFrame
    _frames: dict

    @property
    def warnings(self) -> List[str]:
        """The solver's warnings (soft grains, a shallow bed, a physically empty result...)."""
        return list(self.summary.get("warnings", []))

    @property
    def gravity(self) -> float:
        """numerics.gravity of the run's spec (m/s²)."""
        return float(self.spec.get("numerics", {}).get("gravity", DEFAULT_GRAVITY))

    @property
    def frames(self) -> int:
        """How many frames of the grains the file holds (the first is the bed at touch)."""
        return len(self._frames["time_s"])

    def grains(self, frame: int = -1):
        """The grains of one frame (default the last) as a DataFrame: id, radius_m, x_m, y_m,
        z_m, vx_m_s, vy_m_s, vz_m_s; the frame's time is in .attrs["time_s"]."""
        import pandas as pd
        # The frames are most of a file (two of 10⁶ grains: 100 MB): read only when asked for.
        with _open(self._frames["source"]) as f:
            bed = f["particles/bed"]
            p, v = bed["position/value"][frame], bed["velocity/value"][frame]
            table = pd.DataFrame({"id": bed["id"][:], "radius_m": bed["radius"][:],
                                  "x_m": p[:, 0], "y_m": p[:, 1], "z_m": p[:, 2],
                                  "vx_m_s": v[:, 0], "vy_m_s": v[:, 1], "vz_m_s": v[:, 2]})
        table.attrs["time_s"] = float(self._frames["time_s"][frame])
        return table


def _cell_centres(origin, cell, n):
    return origin + (np.arange(n) + 0.5) * cell


def _text(value):
    return value.decode() if isinstance(value, bytes) else value


@contextlib.contextmanager
def _open(result):
    if isinstance(result, (str, os.PathLike)):
        with h5py.File(result, "r") as f:
            yield f
    else:
        yield result


def read_result(result) -> Result:
    """Reads a result (a path to result.h5 or an open h5py.File) into a Result: the summary and
    spec as dicts, the projectile's kinematics and the crater profile as pandas DataFrames, the
    θ slices and the height maps as numpy arrays, and the grains' frames on demand (grains())."""
    import pandas as pd
    with _open(result) as f:
        summary = summary_of(f)
        summary["warnings"] = [_text(w) for w in np.atleast_1d(summary.get("warnings", []))]
        try:
            spec = json.loads(_text(f["parameters/spec_json"][()]))
        except (KeyError, ValueError):
            spec = {}
        gravity = float(spec.get("numerics", {}).get("gravity", DEFAULT_GRAVITY))
        radius = 0.5 * float(summary.get("projectile_diameter_m", 0.0))
        p = "observables/projectile/"
        t = f[p + "velocity/time"][:]
        x, v, a = f[p + "position/value"][:], f[p + "velocity/value"][:], f[p + "acceleration/value"][:]
        w, force = f[p + "angular_velocity/value"][:], f[p + "contact_force/value"][:]
        kinematics = pd.DataFrame({
            "t_s": t, "step": f[p + "acceleration/step"][:],
            # y = 0 is the bed's free surface: the depth of the projectile's bottom below it.
            "depth_m": radius - x[:, 1],
            "x_m": x[:, 0], "y_m": x[:, 1], "z_m": x[:, 2],
            "vx_m_s": v[:, 0], "vy_m_s": v[:, 1], "vz_m_s": v[:, 2],
            "ax_m_s2": a[:, 0], "ay_m_s2": a[:, 1], "az_m_s2": a[:, 2], "a_y_g": a[:, 1] / gravity,
            "wx_rad_s": w[:, 0], "wy_rad_s": w[:, 1], "wz_rad_s": w[:, 2],
            "fx_n": force[:, 0], "fy_n": force[:, 1], "fz_n": force[:, 2],
        })
        g = f["observables/granular_temperature_slice"]
        theta = g["value"][:]
        origin, cell = g.attrs["origin"], float(g.attrs["cell_size"])
        temperature = TemperatureSlices(
            time_s=g["time"][:], theta=theta, grain_count=g["grain_count"][:],
            x_m=_cell_centres(origin[0], cell, theta.shape[2]),
            y_m=_cell_centres(origin[1], cell, theta.shape[1]),
            plane_z_m=float(g.attrs.get("plane_z", np.nan)))
        hm = f["observables/height_map"]
        initial, final = hm["initial"][:], hm["final"][:]
        origin, cell = hm.attrs["origin"], float(hm.attrs["cell_size"])
        height = HeightChange(x_m=_cell_centres(origin[0], cell, initial.shape[1]),
                              z_m=_cell_centres(origin[1], cell, initial.shape[0]),
                              initial_m=initial, final_m=final)
        c = f["observables/crater_profile"]
        profile = pd.DataFrame({"radius_m": c["radius"][:], "height_change_m": c["height_change"][:]})
        frames = {"source": result, "time_s": f["particles/bed/position/time"][:]}
    return Result(summary=summary, spec=spec, kinematics=kinematics, temperature=temperature,
                  height_change=height, profile=profile, _frames=frames)
