"""The literature's scaling laws for a sphere striking a granular bed, as the solver computes them.

There is one implementation of each law, in C++ (solver/crater/model/scaling/, which the
auto-sizing links); this module calls it through the shared library crater_scaling (its C ABI,
scaling_c_api.h) with ctypes, so the analysis's reference lines are the auto-sizing's numbers.

    from crater_client import scaling
    H = h + scaling.katsuragi_depth(m_p, d1, kappa, V_p)
    scaling.uehara_diameter(7865, 2600, 0.52, 0.015, H)      # D_c, m

Every function takes scalars or numpy arrays (broadcast together) and returns a float for
scalar arguments, otherwise an ndarray. SI units; y is the penetration depth (positive down),
accelerations and forces positive upward. Sources: PHYSICS.md, "Correlations from the
literature"; the C++ headers cite the papers and equations.

The library is found, in order: the environment variable CRATER_SCALING_LIB (a file); beside
the installed binaries (<prefix>/lib, from this package under <prefix>/share/crater/python or
from crater-solve on PATH); the build tree (build/solver/ of the source tree holding this file).
"""
import ctypes
import os
import pathlib
import shutil

import numpy as np

G = 9.81  # m/s², the solver's default gravity
ENV_VAR = "CRATER_SCALING_LIB"
LIBRARY_NAME = "libcrater_scaling.so"
ABI_VERSION = 1  # CRATER_SCALING_ABI_VERSION of scaling_c_api.h

_lib = None


def candidate_paths():
    """The places load_library() looks in, in order (the environment variable's first)."""
    if os.environ.get(ENV_VAR):
        return [pathlib.Path(os.environ[ENV_VAR])]
    here = pathlib.Path(__file__).resolve().parent
    paths = []
    # Installed: <prefix>/share/crater/python/crater_client/scaling.py -> <prefix>/lib.
    if [p.name for p in here.parents[:3]] == ["python", "crater", "share"]:
        paths.append(here.parents[3] / "lib" / LIBRARY_NAME)
    solver = shutil.which("crater-solve")
    if solver:
        paths.append(pathlib.Path(solver).resolve().parent.parent / "lib" / LIBRARY_NAME)
    # Source tree: client/python/crater_client/scaling.py -> build/solver/.
    if [p.name for p in here.parents[:2]] == ["python", "client"]:
        paths.append(here.parents[2] / "build" / "solver" / LIBRARY_NAME)
    return paths


def load_library(path=None):
    """Loads crater_scaling (from path if given, else the first of candidate_paths() that exists)
    and returns the ctypes.CDLL; later calls of the laws use it. Raises FileNotFoundError naming
    every place it looked, or RuntimeError if the library's ABI version is not this module's."""
    global _lib
    tried = [pathlib.Path(path)] if path else candidate_paths()
    found = next((p for p in tried if p.is_file()), None)
    if found is None:
        looked = "\n  ".join(str(p) for p in tried)
        raise FileNotFoundError(
            f"crater_scaling library ({LIBRARY_NAME}) not found; looked in:\n  {looked}\n"
            f"build it (cmake --build build --target crater_scaling) or set {ENV_VAR}")
    lib = ctypes.CDLL(str(found))
    lib.crater_scaling_abi_version.restype = ctypes.c_int
    if lib.crater_scaling_abi_version() != ABI_VERSION:
        raise RuntimeError(f"{found}: ABI version {lib.crater_scaling_abi_version()}, "
                           f"this module needs {ABI_VERSION}")
    _declare(lib)
    _lib = lib
    return lib


# name -> number of double arguments; each returns a double.
_DOUBLE_FUNCTIONS = {
    "lambert_w0": 1, "sphere_mass": 2, "free_fall_speed": 2, "inverse_froude": 3,
    "goldman_umbanhowar_time": 4, "uehara_diameter": 5, "uehara_depth": 5, "seguin_depth": 7,
    "collapse_variable": 2, "collapsed_depth": 3, "katsuragi_d1": 4, "katsuragi_kappa": 5,
    "katsuragi_xi": 2, "katsuragi_depth": 5, "katsuragi_drag": 5,
    "katsuragi_inertial_acceleration": 2, "inertial_acceleration": 5,
}


def _declare(lib):
    for name, count in _DOUBLE_FUNCTIONS.items():
        f = getattr(lib, "crater_" + name)
        f.argtypes = [ctypes.c_double] * count
        f.restype = ctypes.c_double
    lib.crater_seguin_constants.argtypes = [ctypes.POINTER(ctypes.c_double)]
    lib.crater_seguin_constants.restype = None
    lib.crater_expected_crater.argtypes = [ctypes.c_double] * 7 + [ctypes.POINTER(ctypes.c_double)]
    lib.crater_expected_crater.restype = ctypes.c_int


def _library():
    return _lib if _lib is not None else load_library()


def _call(name, *args):
    """Calls crater_<name> element by element over the broadcast arguments."""
    f = getattr(_library(), "crater_" + name)
    arrays = np.broadcast_arrays(*[np.asarray(a, dtype=float) for a in args])
    out = np.array([f(*values) for values in zip(*(a.ravel() for a in arrays))], dtype=float)
    out = out.reshape(arrays[0].shape)
    return float(out) if out.ndim == 0 else out


def lambert_w0(x):
    """W₀(x), the principal branch of w e^w = x (NaN below −1/e)."""
    return _call("lambert_w0", x)


def sphere_mass(density, diameter):
    """m_p = ρ_p π D_p³ / 6 (kg)."""
    return _call("sphere_mass", density, diameter)


def free_fall_speed(drop_height, g=G):
    """V_p = (2 g h)^{1/2} (m/s)."""
    return _call("free_fall_speed", drop_height, g)


def inverse_froude(diameter, impact_speed, g=G):
    """Fr⁻¹ = g D_p / V_p²."""
    return _call("inverse_froude", diameter, impact_speed, g)


def goldman_umbanhowar_time(rho_p, rho, diameter, g=G):
    """Goldman & Umbanhowar's stopping-time scale t_o = (ρ_p/ρ)^{1/4} (D_p/(2g))^{1/2} (s)."""
    return _call("goldman_umbanhowar_time", rho_p, rho, diameter, g)


def uehara_diameter(rho_p, rho, mu_rep, diameter, total_drop):
    """Uehara et al.: D_c = 0.90 (ρ_p/(ρ μ_rep²))^{1/4} D_p^{3/4} H^{1/4} (m)."""
    return _call("uehara_diameter", rho_p, rho, mu_rep, diameter, total_drop)


def uehara_depth(rho_p, rho, mu_rep, diameter, total_drop):
    """Uehara et al.: δ = 0.14 (ρ_p/(ρ μ_rep²))^{1/2} D_p^{2/3} H^{1/3} (m)."""
    return _call("uehara_depth", rho_p, rho, mu_rep, diameter, total_drop)


def seguin_constants():
    """Seguin et al.'s constants as they quote them: {"A": (0.37, 0.01), "beta": (0.61, 0.02),
    "lambda": (0.40, 0.04)}, each (value, uncertainty)."""
    out = (ctypes.c_double * 6)()
    _library().crater_seguin_constants(out)
    return {"A": (out[0], out[1]), "beta": (out[2], out[3]), "lambda": (out[4], out[5])}


def seguin_depth(rho_p, rho, diameter, total_drop, limit="nominal"):
    """Seguin et al.: δ = D_p A (ρ_p/ρ)^β (H/D_p)^λ (m). limit: "nominal" (the quoted values),
    "lower" (each constant minus its uncertainty, what the paper plotted) or "upper"."""
    sign = {"nominal": 0.0, "lower": -1.0, "upper": 1.0}[limit]
    c = {k: v + sign * s for k, (v, s) in seguin_constants().items()}
    return _call("seguin_depth", rho_p, rho, diameter, total_drop, c["A"], c["beta"], c["lambda"])


def collapse_variable(diameter, total_drop):
    """D_p^{2/3} H^{1/3}, the abscissa of the paper's collapse (Fig. morphology2(b)) (m)."""
    return _call("collapse_variable", diameter, total_drop)


def collapsed_depth(depth, phi, n):
    """δ φ^n, the ordinate of the paper's collapse (n = 9/2 there)."""
    return _call("collapsed_depth", depth, phi, n)


def katsuragi_constants(rho_p, rho, mu_rep, diameter, g=G):
    """(d₁, κ) from μ_rep: d₁/D_p = (0.25/μ_rep)(ρ_p/ρ), κ D_p/(m_p g) = 12 μ_rep (ρ/ρ_p)^{1/2}
    (m, N/m); the paper's 0.0189 m and 37.6287 N/m at μ_rep = 0.6."""
    return (_call("katsuragi_d1", rho_p, rho, mu_rep, diameter),
            _call("katsuragi_kappa", rho_p, rho, mu_rep, diameter, g))


def katsuragi_xi(mass, d1):
    """ξ = m_p/d₁ (kg/m), the inertial coefficient of the drag ξ V² + κ y."""
    return _call("katsuragi_xi", mass, d1)


def katsuragi_depth(mass, d1, kappa, impact_speed, g=G):
    """Katsuragi & Durian's depth at rest under the drag m_p V²/d₁ + κ y, through W₀ (m)."""
    return _call("katsuragi_depth", mass, d1, kappa, impact_speed, g)


def katsuragi_drag(mass, d1, kappa, speed, depth):
    """F = m_p V²/d₁ + κ y (N, upward)."""
    return _call("katsuragi_drag", mass, d1, kappa, speed, depth)


def katsuragi_inertial_acceleration(d1, speed):
    """The model's a_y,inertial = ξ V²/m_p = V²/d₁ (m/s²): Katsuragi's line in a_y,inertial vs V²."""
    return _call("katsuragi_inertial_acceleration", d1, speed)


def inertial_acceleration(a_y, depth, kappa, mass, g=G):
    """The measured a_y,inertial = a_y + g − (κ/m_p) y (m/s²), a_y = F_p/m_p positive upward."""
    return _call("inertial_acceleration", a_y, depth, kappa, mass, g)


def expected_crater(rho_p, rho, mu_rep, diameter, drop_height, impact_speed=None, g=G):
    """The auto-sizing's expected crater (the solver's expected_crater): a dict of
    depth_katsuragi, depth_uehara, diameter_uehara and total_drop = h + δ_Katsuragi (m), floats or
    arrays. impact_speed defaults to the free fall from drop_height."""
    if impact_speed is None:
        impact_speed = free_fall_speed(drop_height, g)
    f = _library().crater_expected_crater
    arrays = np.broadcast_arrays(*[np.asarray(a, dtype=float) for a in
                                   (diameter, rho_p, rho, mu_rep, drop_height, impact_speed, g)])
    out = np.empty(arrays[0].shape + (4,))
    flat = out.reshape(-1, 4)
    buffer = (ctypes.c_double * 4)()
    for i, values in enumerate(zip(*(a.ravel() for a in arrays))):
        f(*values, buffer)
        flat[i] = buffer[:]
    keys = ("depth_katsuragi", "depth_uehara", "diameter_uehara", "total_drop")
    return {k: (float(out[..., j]) if out.ndim == 1 else out[..., j]) for j, k in enumerate(keys)}
