"""The projectile series (validation_projectile: ρ_p and D_p on the loosest beds at one height):
δ and D_c against ρ_p and D_p with Uehara's and Katsuragi & Durian's lines."""
import matplotlib.pyplot as plt
import numpy as np

from crater_client import scaling
from figure_style import errorbar, log_ticks, save
from validation_data import GRAIN_DENSITY, GRAVITY, PROJECTILE_DENSITY, point_stats
from verdicts import per_bed_power_law

DENSITY, DIAMETER = "projectile.material.density", "projectile.diameter"
REFERENCE = {DENSITY: PROJECTILE_DENSITY, DIAMETER: 0.015}  # the other studies' steel sphere


def _series(runs, axis, other):
    """The runs along `axis` at one value of `other`: the reference projectile's if the study has
    it, else the most common one."""
    values = runs[other].round(9)
    ref = REFERENCE[other]
    pick = ref if np.isclose(values, ref).any() else values.mode().iloc[0]
    return runs[np.isclose(values, pick)], pick


def _with_total_drop(runs):
    """H_m = h + δ; h from V_p when the study has no drop-height axis (h = V_p²/2g)."""
    if "H_m" in runs:
        return runs
    return runs.assign(H_m=runs["impact_speed_m_s"] ** 2 / (2 * GRAVITY) + runs["penetration_depth_m"])


def with_projectile_columns(runs):
    """ρ_p and D_p as columns: the study varies them through named cases (make_studies.py), so
    they are read from each run's summary (D_p, and ρ_p from m_p and D_p) when not an axis."""
    if DIAMETER not in runs:
        runs = runs.assign(**{DIAMETER: runs["projectile_diameter_m"]})
    if DENSITY not in runs:
        volume = np.pi / 6 * runs["projectile_diameter_m"] ** 3
        runs = runs.assign(**{DENSITY: (runs["projectile_mass_kg"] / volume).round(3)})
    return runs


def projectile_series(runs, d_col, mu_rep, out):
    """The 2 × 2 figure (δ, D_c against ρ_p, D_p) and the per-bed exponents as text lines."""
    runs = _with_total_drop(with_projectile_columns(runs))
    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    lines = []
    for column, (axis, other, unit, scale) in enumerate(((DENSITY, DIAMETER, "kg/m³", 1.0), (DIAMETER, DENSITY, "mm", 1e3))):
        series, fixed = _series(runs, axis, other)
        if series[axis].nunique() < 2:
            for row in (0, 1):
                axes[row, column].set_title(f"{axis}: one value only")
            continue
        stats = point_stats(series, [axis], ["penetration_depth_m", d_col, "H_m", "impact_speed_m_s"])
        x = stats[axis].to_numpy(dtype=float)
        rho = x if axis == DENSITY else np.full_like(x, fixed)
        d_p = x if axis == DIAMETER else np.full_like(x, fixed)
        h_total, speed = stats["H_m_mean"].to_numpy(), stats["impact_speed_m_s_mean"].to_numpy()
        uehara_delta = [scaling.uehara_depth(r, GRAIN_DENSITY, mu_rep, d, h) for r, d, h in zip(rho, d_p, h_total)]
        uehara_d = [scaling.uehara_diameter(r, GRAIN_DENSITY, mu_rep, d, h) for r, d, h in zip(rho, d_p, h_total)]
        katsuragi = []
        for r, d, v in zip(rho, d_p, speed):
            d1, kappa = scaling.katsuragi_constants(r, GRAIN_DENSITY, mu_rep, d, GRAVITY)
            katsuragi.append(scaling.katsuragi_depth(scaling.sphere_mass(r, d), d1, kappa, v, GRAVITY))
        for row, (name, label, lines_of_law) in enumerate((
                ("penetration_depth_m", "δ (mm)", [("Uehara et al.", uehara_delta, "k--"), ("Katsuragi & Durian", katsuragi, "k:")]),
                (d_col, "$D_c$ (mm)", [("Uehara et al.", uehara_d, "k--")]))):
            ax = axes[row, column]
            errorbar(ax, scale * x, stats, name, "crater", 1e3)
            for law, values, style in lines_of_law:
                ax.plot(scale * x, 1e3 * np.asarray(values), style, lw=1, label=f"{law} (μ_rep = {mu_rep:.2f})")
            ax.set(xscale="log", yscale="log", xlabel=f"{'ρ_p' if axis == DENSITY else 'D_p'} ({unit})", ylabel=label,
                   title=f"{other} = {fixed:g}")
            log_ticks(ax)
            ax.legend(fontsize=7)
            exponent = per_bed_power_law(series, axis, axis, name)[0]
            symbol = "ρ_p" if axis == DENSITY else "D_p"
            lines.append(f"{'δ' if row == 0 else 'D_c'} ∝ {symbol}^{exponent.text()}")
    save(fig, out, "projectile_series.png")
    return lines
