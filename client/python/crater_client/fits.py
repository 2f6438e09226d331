"""Fits of the paper's scaling laws to measured craters, each with its uncertainty.

    from crater_client import fits
    f = fits.fit_power_law(H, D_c, groups=point)      # D_c = A H^b
    print(f.exponent, "±", f.exponent_sigma)          # bootstrap over replicas
    c = fits.fit_collapse_exponent(delta, phi, H, groups=point)   # δ φ^n ∝ H^b
    k = fits.fit_katsuragi_drag(a_y, y, V, mass=m_p, runs=run)   # a_y + g = V²/d₁ + (κ/m_p) y

Which uncertainty each returns:
- fit_power_law, fit_collapse_exponent: the *_sigma fields are bootstrap standard deviations,
  resampling the replicas within each point (a point is a value of `groups`, by default each
  distinct x) with replacement and refitting, so that a point keeps its number of replicas and
  the spread between replicas (different beds) is what the error reflects. The *_sigma_cov
  fields are the least-squares covariance (residual variance times (XᵀX)⁻¹ of the log-log fit),
  which assumes independent, equal-variance residuals in log y.
- fit_katsuragi_drag: the least-squares covariance, and, given runs=, a bootstrap over whole
  runs. Samples along one trajectory are correlated, so the covariance error is a lower bound;
  quote the bootstrap one when there are several runs.

Only numpy is needed (Debian's python3-numpy). The laws themselves are in crater_client.scaling
(the solver's C++ through ctypes); nothing here reimplements one.
"""
import dataclasses
import warnings

import numpy as np

G = 9.81  # m/s²


@dataclasses.dataclass
class PowerLawFit:
    """y = prefactor x^exponent. *_sigma: bootstrap over replicas (NaN without replicas);
    *_sigma_cov: the log-log least-squares covariance; exponent_interval: the bootstrap's
    2.5-97.5 % percentiles."""
    exponent: float
    exponent_sigma: float
    exponent_sigma_cov: float
    exponent_interval: tuple
    prefactor: float
    prefactor_sigma: float
    prefactor_sigma_cov: float
    n_samples: int
    n_points: int
    n_boot: int
    uncertainty: str = "bootstrap over replicas within each point; also the fit's covariance"


@dataclasses.dataclass
class CollapseFit:
    """δ φ^n = prefactor x^exponent across all φ. n_sigma and exponent_sigma: bootstrap over
    replicas; *_sigma_cov: the least-squares covariance; scatter: rms of log(δ φ^n) about the
    master power law at the fitted n (compare collapse_scatter(4.5, ...))."""
    n: float
    n_sigma: float
    n_sigma_cov: float
    n_interval: tuple
    exponent: float
    exponent_sigma: float
    exponent_sigma_cov: float
    prefactor: float
    scatter: float
    n_samples: int
    n_points: int
    n_boot: int
    uncertainty: str = "bootstrap over replicas within each point; also the fit's covariance"


@dataclasses.dataclass
class KatsuragiFit:
    """a_y + g = V²/d₁ + (κ/m_p) y. *_sigma_cov: least-squares covariance (a lower bound: the
    samples of one run are correlated); *_sigma_boot: bootstrap over runs (NaN without runs=).
    kappa and xi = m_p/d₁ are NaN without mass=; kappa_per_mass = κ/m_p always."""
    d1: float
    d1_sigma_cov: float
    d1_sigma_boot: float
    kappa_per_mass: float
    kappa_per_mass_sigma_cov: float
    kappa_per_mass_sigma_boot: float
    kappa: float
    kappa_sigma_cov: float
    kappa_sigma_boot: float
    xi: float
    xi_sigma_cov: float
    xi_sigma_boot: float
    n_samples: int
    n_runs: int
    uncertainty: str = "the fit's covariance; bootstrap over runs when runs are given"


def _least_squares(design, target):
    """(coefficients, covariance) of target ≈ design @ coefficients, covariance from the residual
    variance with N − p degrees of freedom."""
    coefficients, _, rank, _ = np.linalg.lstsq(design, target, rcond=None)
    n, p = design.shape
    if rank < p or n <= p:
        raise ValueError(f"the fit needs {p} independent regressors and more than {p} samples")
    residual = target - design @ coefficients
    variance = residual @ residual / (n - p)
    return coefficients, variance * np.linalg.inv(design.T @ design)


def _group_indices(groups, n):
    """The sample indices of each distinct label (a label: one value, or one row of a 2-D
    array-like such as a (φ, h) pair)."""
    rows = np.asarray(groups, dtype=object).reshape(n, -1).tolist()
    members = {}
    for i, row in enumerate(rows):
        members.setdefault(tuple(row), []).append(i)
    return [np.array(i) for i in members.values()]


def _bootstrap_rows(indices, n_boot, seed):
    """(n_boot, N) sample indices, each row resampling every group within itself, or None when
    no group has two members (nothing to resample)."""
    if all(len(i) < 2 for i in indices):
        warnings.warn("no point has two replicas: the bootstrap uncertainty is NaN; pass groups= "
                      "(the label of each sample's study point)", stacklevel=3)
        return None
    rng = np.random.default_rng(seed)
    return np.concatenate([i[rng.integers(0, len(i), size=(n_boot, len(i)))] for i in indices],
                          axis=1)


def _small_sample_factor(indices):
    """sqrt(n/(n − 1)), n the replicas per point (harmonic mean over the points that have two or
    more): resampling n values with replacement gives a variance (n − 1)/n of theirs, 2/3 for the
    3 replicas a study point has, so the plain bootstrap σ would be 18 % low."""
    sizes = np.array([len(i) for i in indices if len(i) >= 2], dtype=float)
    n = len(sizes) / np.sum(1.0 / sizes)
    return float(np.sqrt(n / (n - 1.0)))


def _spread(draws, estimate, factor):
    """(σ, 2.5-97.5 % interval) of bootstrap draws, their deviations from the estimate scaled by
    the small-sample factor."""
    scaled = estimate + factor * (draws - np.mean(draws))
    interval = tuple(float(v) for v in np.percentile(scaled, [2.5, 97.5]))
    return float(np.std(scaled, ddof=1)), interval


def _batched_least_squares(design, target, rows):
    """Coefficients of the least squares on each bootstrap row: (n_boot, p)."""
    a, b = design[rows], target[rows]  # (n_boot, N, p), (n_boot, N)
    normal = np.einsum("kni,knj->kij", a, a)
    right = np.einsum("kni,kn->ki", a, b)
    return np.linalg.solve(normal, right[..., None])[..., 0]


def _bootstrap_coefficients(design, target, indices, n_boot, seed):
    """(coefficients of each resample over replicas within their point, the small-sample
    factor), or None when no point has two replicas to resample."""
    rows = _bootstrap_rows(indices, n_boot, seed)
    if rows is None:
        return None
    return _batched_least_squares(design, target, rows), _small_sample_factor(indices)


def _positive(name, values):
    values = np.asarray(values, dtype=float).ravel()
    if not np.all(values > 0):
        raise ValueError(f"{name} must be positive for a power-law fit")
    return values


def fit_power_law(x, y, groups=None, n_boot=2000, seed=0):
    """Fits y = A x^b by least squares on log y = log A + b log x over every sample.

    x, y: 1-D arrays, one entry per replica (replicas of a point repeat its x). groups: the point
    each sample belongs to (any labels; default its x). Returns a PowerLawFit whose exponent_sigma
    and prefactor_sigma are bootstrap standard deviations over replicas resampled within their
    point, and *_sigma_cov the covariance-based ones."""
    lx, ly = np.log(_positive("x", x)), np.log(_positive("y", y))
    if lx.shape != ly.shape:
        raise ValueError("x and y must have the same length")
    design = np.column_stack([np.ones_like(lx), lx])
    (log_a, b), cov = _least_squares(design, ly)
    indices = _group_indices(lx if groups is None else groups, len(lx))
    bootstrap = _bootstrap_coefficients(design, ly, indices, n_boot, seed)
    if bootstrap is None:
        sigma_b = sigma_a = np.nan
        interval = (np.nan, np.nan)
    else:
        boot, factor = bootstrap
        sigma_b, interval = _spread(boot[:, 1], b, factor)
        sigma_a = float(np.exp(log_a)) * _spread(boot[:, 0], log_a, factor)[0]
    prefactor = float(np.exp(log_a))
    return PowerLawFit(exponent=float(b), exponent_sigma=sigma_b,
                       exponent_sigma_cov=float(np.sqrt(cov[1, 1])), exponent_interval=interval,
                       prefactor=prefactor, prefactor_sigma=sigma_a,
                       prefactor_sigma_cov=prefactor * float(np.sqrt(cov[0, 0])),
                       n_samples=len(lx), n_points=len(indices), n_boot=n_boot)


def _collapse_design(phi, x):
    lphi, lx = np.log(_positive("phi", phi)), np.log(_positive("x", x))
    return np.column_stack([np.ones_like(lx), lx, lphi])


def collapse_scatter(n, delta, phi, x):
    """The rms of log(δ φ^n) about its own least-squares power law in x: how well φ^n collapses
    the data onto one power law (smaller is better)."""
    ly = np.log(_positive("delta", delta)) + n * np.log(_positive("phi", phi))
    design = _collapse_design(phi, x)[:, :2]
    coefficients, _, _, _ = np.linalg.lstsq(design, ly, rcond=None)
    residual = ly - design @ coefficients
    return float(np.sqrt(np.mean(residual**2)))


def fit_collapse_exponent(delta, phi, x, groups=None, n_boot=2000, seed=0):
    """Finds the n for which δ φ^n lies closest to one power law A x^b across all φ (the paper's
    Eq. proposed_fitting, n = 9/2; x = H, or D_p^{2/3} H^{1/3} from scaling.collapse_variable).

    Minimising the squared scatter of log δ + n log φ about a line in log x is a linear least
    squares, log δ = log A + b log x − n log φ, so n is found exactly (no grid) and needs φ to
    vary independently of x. delta, phi, x: one entry per replica (φ measured per bed). groups:
    the study point of each sample (e.g. nominal φ and h); the default, distinct (x, φ) pairs,
    leaves nothing to resample when x or φ is measured per replica. Returns a CollapseFit with
    n_sigma and exponent_sigma by bootstrap over replicas, *_sigma_cov from the covariance."""
    ly = np.log(_positive("delta", delta))
    design = _collapse_design(phi, x)
    (log_a, b, minus_n), cov = _least_squares(design, ly)
    if groups is None:
        groups = np.column_stack([design[:, 1], design[:, 2]])
    indices = _group_indices(groups, len(ly))
    bootstrap = _bootstrap_coefficients(design, ly, indices, n_boot, seed)
    if bootstrap is None:
        sigma_n = sigma_b = np.nan
        interval = (np.nan, np.nan)
    else:
        boot, factor = bootstrap
        sigma_n, interval = _spread(-boot[:, 2], -minus_n, factor)
        sigma_b = _spread(boot[:, 1], b, factor)[0]
    n = -float(minus_n)
    return CollapseFit(n=n, n_sigma=sigma_n, n_sigma_cov=float(np.sqrt(cov[2, 2])),
                       n_interval=interval, exponent=float(b), exponent_sigma=sigma_b,
                       exponent_sigma_cov=float(np.sqrt(cov[1, 1])),
                       prefactor=float(np.exp(log_a)), scatter=collapse_scatter(n, delta, phi, x),
                       n_samples=len(ly), n_points=len(indices), n_boot=n_boot)


def _katsuragi_uncertainties(p, cov, mass):
    """d₁ = 1/p₀, κ/m_p = p₁, ξ = m_p p₀, κ = m_p p₁ and their first-order errors."""
    s0, s1 = np.sqrt(cov[0, 0]), np.sqrt(cov[1, 1])
    m = np.nan if mass is None else mass
    return {"d1": (1.0 / p[0], s0 / p[0] ** 2), "kappa_per_mass": (p[1], s1),
            "kappa": (m * p[1], m * s1), "xi": (m * p[0], m * s0)}


def _katsuragi_run_bootstrap(design, target, run_indices, mass, n_boot, seed):
    """σ of d₁, κ/m_p, κ and ξ over refits on whole runs drawn with replacement."""
    n_runs = len(run_indices)
    rng = np.random.default_rng(seed)
    draws = []
    for _ in range(n_boot):
        pick = np.concatenate([run_indices[i] for i in rng.integers(0, n_runs, n_runs)])
        draws.append(np.linalg.lstsq(design[pick], target[pick], rcond=None)[0])
    draws = np.array(draws)
    m = np.nan if mass is None else mass
    values = {"d1": 1.0 / draws[:, 0], "kappa_per_mass": draws[:, 1], "kappa": m * draws[:, 1],
              "xi": m * draws[:, 0]}
    # Resampling n runs loses the same (n − 1)/n of the variance as resampling replicas.
    factor = np.sqrt(n_runs / (n_runs - 1.0))
    return {k: float(factor * np.std(v, ddof=1)) for k, v in values.items()}


def fit_katsuragi_drag(a_y, depth, speed, mass=None, g=G, runs=None, n_boot=2000, seed=0):
    """Fits Katsuragi & Durian's drag to a projectile's samples: a_y + g = V²/d₁ + (κ/m_p) y, a
    linear least squares in (1/d₁, κ/m_p) with no intercept (the model has none).

    a_y: upward acceleration F_p/m_p; depth: penetration y (positive down); speed: V = dy/dt.
    Pass only the penetration phase (V > 0, before the stop). mass: m_p, for κ and ξ = m_p/d₁.
    runs: the run of each sample; with two or more runs the *_sigma_boot fields are a bootstrap
    over whole runs. Returns a KatsuragiFit; *_sigma_cov are covariance errors (a lower bound)."""
    target = np.asarray(a_y, dtype=float).ravel() + g
    v, y = np.asarray(speed, dtype=float).ravel(), np.asarray(depth, dtype=float).ravel()
    design = np.column_stack([v * v, y])
    p, cov = _least_squares(design, target)
    fit = _katsuragi_uncertainties(p, cov, mass)
    run_indices = [np.arange(len(target))] if runs is None else _group_indices(runs, len(target))
    boot = {k: np.nan for k in fit}
    if len(run_indices) >= 2:
        boot = _katsuragi_run_bootstrap(design, target, run_indices, mass, n_boot, seed)
    return KatsuragiFit(
        **{k: float(fit[k][0]) for k in fit},
        **{k + "_sigma_cov": float(fit[k][1]) for k in fit},
        **{k + "_sigma_boot": boot[k] for k in fit},
        n_samples=len(target), n_runs=len(run_indices))
