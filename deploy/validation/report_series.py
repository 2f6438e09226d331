"""The report's sections for the studies beside the height × φ one: the friction cases
(result 7), the spin (result 8), the projectile series and the scale check; and the note on
which φ the figures use."""
import math

import pandas as pd

import figures_friction_spin as fs
import figures_projectile as proj
from figure_style import ERROR_BARS
from report_text import pm
from validation_data import (BOTTOM_CLEARANCE_DP, HEIGHT, SETTLING_FRICTION, bottom_reached, censored, definition,
                             has_column, loosest, near_bottom, point_stats)
from verdicts import FAILS, PENDING, Clause, difference, in_band, over_beds, pending, positive, ratio, worst_of

STEMS = ("validation_height_packing", "validation_spin", "validation_friction", "validation_scale",
         "validation_projectile")
# The paper's figures for spin are at K_ω/K_v = 2 (about y), where result 8's changes are read.
PAPER_TOP_SPIN = 2.0
# The paper's fit δ = 0.014 + (K_ω/K_v)^0.075 (its spin figure).
SPIN_EXPONENT = 0.075
# "No rebound": Δy_rebound at most 0.1 % of D_p (15 µm for D_p = 15 mm), a tenth of what the
# frictional beds give at h = 0.1 m in the study of 2026-12-16.
NO_REBOUND = 1e-3


def packing_note(runs):
    """Which φ the figures use: the bulk φ per packing, and the surface φ beside it when the
    results have it."""
    parts = []
    for mu, group in runs.groupby(SETTLING_FRICTION, sort=True):
        bulk = group.groupby("seed")["packing_fraction"].first()
        text = f"μ_settling = {mu:g}: bulk φ = {bulk.mean():.3f}"
        if has_column(group, "packing_fraction_surface"):
            surface = group.groupby("seed")["packing_fraction_surface"].mean()
            text += f", surface φ (within 2 D_p below it) = {surface.mean():.3f}"
        parts.append(text)
    return ("φ in the figures and labels is the bulk value (away from the surface), mean over beds; "
            + "; ".join(parts) + ("" if has_column(runs, "packing_fraction_surface") else
                                  " (the surface φ is not in these results)") + ".")


def no_rebound(paper, estimate, d_p, measured):
    """A clause "no rebound": Δy_rebound/D_p in [−∞, NO_REBOUND]."""
    return in_band(paper, f"Δy_rebound ≤ {100 * NO_REBOUND:g} % of D_p", estimate.scaled(1 / d_p), -math.inf, NO_REBOUND,
                   measured)


def friction(report, collected, runs, members):
    """Result 7: frictionless against frictional at h = 0.1 m (or the first common height).
    `members`: every member of the study, the failed too (the bottom reached)."""
    if not len(runs):
        return
    d_col, d_words = definition(runs, "crater_diameter_far_field")
    flag, rule = censored(runs)
    runs = runs.assign(**{d_col: runs[d_col].where(runs[d_col] > 0)})  # D_c = 0: no crater found, not a size
    bottom = fs.BottomCensored(near_bottom(runs), bottom_reached(members))
    fit = fs.friction_cases(collected, runs, d_col, flag, bottom, report.figures)
    all_runs, runs, flag = runs, runs[~bottom.near], flag[~bottom.near]
    on_all, off_all = runs[runs[fs.FRICTION] == fs.ALL_ON], runs[runs[fs.FRICTION] == fs.ALL_OFF]
    heights = sorted(set(on_all[HEIGHT]) & set(off_all[HEIGHT]))
    if not heights:
        report.row(7, "frictionless: δ ~4×, D_c ~1.5×, t_c ~4×, no rebound", "~4×, ~1.5×, ~4×", "pending", [])
        return
    h = 0.1 if 0.1 in heights else heights[0]
    on, off = on_all[on_all[HEIGHT] == h], off_all[off_all[HEIGHT] == h]
    band = lambda paper: (0.65 * paper, 1.35 * paper)  # noqa: E731 (the paper's "~": within 35 %)
    r_delta = ratio(over_beds(off, "penetration_depth_m"), over_beds(on, "penetration_depth_m"))
    clauses = [in_band(f"δ ~4× (h = {h:g} m)", "within 35 % of 4", r_delta, *band(4.0), f"×{r_delta.text()}")]
    if off[d_col].notna().any() and on[d_col].notna().any():
        r_d = ratio(over_beds(off, d_col), over_beds(on, d_col))
        clauses.append(in_band(f"D_c ~1.5× (h = {h:g} m)", "within 35 % of 1.5", r_d, *band(1.5), f"×{r_d.text()}"))
        d_text = f"D_c ×{pm(r_d.value, r_d.half)}"
    else:
        clauses.append(pending(f"D_c ~1.5× (h = {h:g} m)", "within 35 % of 1.5",
                               f"no crater found without friction ({d_words})"))
        d_text = "D_c: no crater found"
    off_cut = flag.loc[off.index]
    t_on = over_beds(on[~flag.loc[on.index]], "stopping_time_s")
    if off_cut.all():
        bound = off["stopping_time_s"].min() / t_on.value if t_on.n else math.nan
        measured = f"×≥{bound:.2f} (censored: a lower bound)"
        clauses.append(Clause(f"t_c ~4× (h = {h:g} m)", "within 35 % of 4", measured,
                              FAILS if bound > 1.35 * 4.0 else PENDING,
                              "its lower bound exceeds the band" if bound > 1.35 * 4.0 else
                              "t_c censored without friction: only a lower bound"))
    else:
        r_t = ratio(over_beds(off[~off_cut], "stopping_time_s"), t_on)
        clauses.append(in_band(f"t_c ~4× (h = {h:g} m)", "within 35 % of 4", r_t, *band(4.0),
                               f"×{r_t.text()} ({int(off_cut.sum())} censored left out)"))
    d_p = runs["projectile_diameter_m"].iloc[0]
    reb = over_beds(off_all, "rebound_m")
    clauses.append(no_rebound("no rebound without friction", reb, d_p, f"Δy_rebound/D_p = {reb.text(scale=1 / d_p, digits=2)}"))
    r90 = ratio(over_beds(off, fs.FRICTION_TIMES), over_beds(on, fs.FRICTION_TIMES))
    text = (f"h = {h:g} m: δ ×{pm(r_delta.value, r_delta.half)}, {d_text}, t_90 ×{pm(r90.value, r90.half)} "
            f"(t_90 not a clause: the paper's is t_c)")
    report.row(7, "frictionless: δ ~4×, D_c ~1.5×, t_c ~4×, no rebound", "~4×, ~1.5×, ~4× (t_c)", text, clauses)
    fit_text = (f" Without friction D_c ∝ H^b with b = {fit.text()} (per-bed fits over {off_all[HEIGHT].nunique()} "
                "heights; the paper: H^{1/4})." if fit is not None and fit.n else
                f" D_c ∝ H^b is not fitted without friction: {off_all[HEIGHT].nunique()} heights are clear of the "
                "bottom, too few for an exponent.")
    near, reached = all_runs[bottom.near], bottom.reached
    bottom_text = (f" The bottom: a run whose projectile stopped within {BOTTOM_CLEARANCE_DP:g} D_p of the container's "
                   f"bottom did not strike a semi-infinite bed; it is a lower bound of δ, not a measurement, and is "
                   f"left out of every mean and fit ({len(near)} runs: "
                   + (", ".join(f"{case}, h = {h:g} m" for (case, h), _ in near.groupby([fs.FRICTION, HEIGHT])) or "none")
                   + f"; open ▿). {len(reached)} members ended when the projectile reached the bottom ("
                   + (", ".join(f"{case}, h = {h:g} m" for (case, h), _ in reached.groupby([fs.FRICTION, HEIGHT])) or "none")
                   + "; filled ▾ at the bed's depth): the study's 69–77 mm bed, the paper's, is too shallow for them.")
    report.section("7. Friction cases", "friction_cases.png",
                   f"D_c here: {d_words}; a point without a crater is drawn as a cross on the axis, not as D_c = 0. "
                   f"Censored t_c ({rule}): {int(flag.sum())} of {len(runs)} runs, open triangles at their lower bound, "
                   f"left out of every mean; t_c's axis is cut at 0 (an interval over 2 beds, t = 12.7, reaches below)."
                   f"{bottom_text} {ERROR_BARS}.{fit_text}\n\n" + report.clause_list(7))


def spin(report, collected, spin_runs, height_runs):
    """Result 8: spin about y from K_ω/K_v = 0 (the height study's h = 0.1 m on the same beds) to 2."""
    no_spin = loosest(height_runs)[lambda r: r[HEIGHT] == 0.1]
    runs = fs.spin_table(spin_runs, no_spin)
    d_col, d_words = definition(runs, "crater_diameter")
    flag, _ = censored(runs)
    runs = runs.assign(stopping_time_s=runs["stopping_time_s"].where(~flag))
    about_y, by_axis, n_fit, by_axis_caption = fs.spin(collected, runs, d_col, report.figures)
    fs.crater_top_views(collected, runs, report.figures)
    base = runs[runs["ratio"] == 0.0]
    top_k = runs.loc[runs["axis"] == "y", "ratio"].max()
    d_p = runs["projectile_diameter_m"].iloc[0]
    paper = [("δ +40 % at K = 2", "×1.3–1.5 (±10 points)"), ("D_c +20 % at K = 2", "×1.1–1.3 (±10 points)"),
             ("rebound suppressed at every K ≥ 0.1", f"Δy_rebound ≤ {100 * NO_REBOUND:g} % of D_p"),
             ("t_c grows slightly at K = 2", "×1.0–1.3"), ("spin about x or z: lower δ than about y (K = 1)",
                                                          "δ_y − δ_x and δ_y − δ_z above 0")]
    if top_k < PAPER_TOP_SPIN or not len(base):
        clauses = [pending(p, t, f"no K_ω/K_v = {PAPER_TOP_SPIN:g} runs yet") for p, t in paper]
        report.row(8, "spin (ω_y), K_ω/K_v 0 → 2: δ +40 %, D_c +20 %; rebound gone at 0.1", "+40 %, +20 %",
                   f"largest K so far {top_k:g}", clauses)
    else:
        top = runs[(runs["axis"] == "y") & (runs["ratio"] == top_k)]
        r_delta = ratio(over_beds(top, "penetration_depth_m"), over_beds(base, "penetration_depth_m"))
        r_d = ratio(over_beds(top, d_col), over_beds(base, d_col))
        r_t = ratio(over_beds(top, "stopping_time_s"), over_beds(base, "stopping_time_s"))
        rebound = [no_rebound("", over_beds(g, "rebound_m"), d_p, f"K = {k:g}: {over_beds(g, 'rebound_m').text(unit=' mm', scale=1e3)}")
                   for k, g in runs[(runs["axis"] == "y") & (runs["ratio"] >= 0.1)].groupby("ratio")]
        y1 = over_beds(runs[(runs["axis"] == "y") & (runs["ratio"] == 1.0)], "penetration_depth_m")
        lower = []
        for axis in ("x", "z"):
            other = runs[(runs["axis"] == axis) & (runs["ratio"] == 1.0)]
            d = difference(y1, over_beds(other, "penetration_depth_m"))
            lower.append(positive("", "", d, f"δ_y − δ_{axis} = {d.text(unit=' mm', scale=1e3)}") if len(other)
                         else pending("", "", f"no K = 1 runs about {axis}"))
        clauses = [in_band(paper[0][0], paper[0][1], r_delta, 1.3, 1.5, f"×{r_delta.text()}"),
                   in_band(paper[1][0], paper[1][1], r_d, 1.1, 1.3, f"×{r_d.text()}"),
                   worst_of(paper[2][0], paper[2][1], rebound),
                   in_band(paper[3][0], paper[3][1], r_t, 1.0, 1.3, f"×{r_t.text()}"),
                   worst_of(paper[4][0], paper[4][1], lower)]
        if n_fit.n:  # the paper's fit to its 5 points gives no uncertainty: the band is a third of n
            clauses.append(in_band("δ ∝ (K_ω/K_v)^0.075 (about y, K > 0)", "n within 0.05–0.10", n_fit,
                                   SPIN_EXPONENT * 2 / 3, SPIN_EXPONENT * 4 / 3, f"n = {n_fit.text()}"))
        report.row(8, "spin (ω_y), K_ω/K_v 0 → 2: δ +40 %, D_c +20 %; rebound gone at 0.1; t_c grows slightly",
                   "+40 %, +20 %", f"K = {top_k:g}: δ ×{pm(r_delta.value, r_delta.half)}, D_c ×{pm(r_d.value, r_d.half)}",
                   clauses)
    fit_text = f"δ ∝ (K_ω/K_v)^n over K > 0 about y: n = {n_fit.text()}." if n_fit.n else ""
    report.section("8. Spin", "spin.png", f"K_ω/K_v = 0 is the height study's h = 0.1 m point on the same beds. D_c here: "
                   f"{d_words}. {ERROR_BARS}.")
    report.section("", "spin_depth_fit.png", fit_text)
    report.section("", "spin_by_axis.png", by_axis_caption)
    report.section("", "crater_top_views.png", fs.TOP_VIEW_CAPTION + "\n\n" + report.clause_list(8))
    report.table("spin_about_y", about_y)
    report.table("spin_by_axis", by_axis)


def projectile(report, runs, mu_rep):
    """The projectile series (not one of the paper's 8 results): D_c and δ against ρ_p and D_p
    with Uehara's and Katsuragi's lines, and the exponents fitted per bed."""
    if not len(runs):
        return
    d_col, d_words = definition(runs, "crater_diameter")
    runs = proj.with_projectile_columns(runs)
    lines = proj.projectile_series(runs, d_col, mu_rep, report.figures)
    report.section("The projectile series: density and diameter", "projectile_series.png",
                   f"The loosest beds at one height; D_c here: {d_words}. {ERROR_BARS}. "
                   "Exponents fitted per bed (Uehara et al.: δ ∝ ρ_p^{1/2} D_p^{2/3}, D_c ∝ ρ_p^{1/4} D_p^{3/4}): "
                   + ("; ".join(lines) or "too few values for a fit") + ".")
    report.table("projectile_points", point_stats(runs, [proj.DENSITY, proj.DIAMETER], ["penetration_depth_m", d_col]))


def scale(report, k3, k4, columns):
    """What the grain scale costs: δ, D_c and a_y,peak at h = 0.1 m for k = 3 and k = 4."""
    loose3 = loosest(k3)[lambda r: r[HEIGHT] == 0.1].assign(k=3)
    both = point_stats(pd.concat([loose3, k4.assign(k=4)]), ["k"], [c for c in columns if c in k4 and c in loose3])
    report.table("scale", both)
    lines = [f"- k = {int(r['k'])} (n = {int(r['n'])} beds): δ = {pm(1e3 * r['penetration_depth_m_mean'], 1e3 * r['penetration_depth_m_ci'])} mm, "
             f"D_c = {pm(1e3 * r['crater_diameter_m_mean'], 1e3 * r['crater_diameter_m_ci'])} mm, "
             f"a_y,peak = {pm(r['peak_acceleration_g_mean'], r['peak_acceleration_g_ci'])} g"
             for _, r in both.iterrows()]
    report.section("Scale: what coarser grains cost", None,
                   "\n".join(lines) + "\n\n± : 95 % intervals over beds (t·se, replicas of a bed averaged first).")

