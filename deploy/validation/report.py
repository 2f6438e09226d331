#!/usr/bin/python3
"""Writes docs/validation.md, its figures (PNG) and tables (CSV) under docs/validation/ from the
runs run_studies.py collected. Whatever has not finished yet is marked pending, so the report
can be written at any point of the reproduction (deploy/validation/reproduce.sh --no-wait).
Every verdict is the rule of verdicts.py applied to the result's clauses.

usage: report.py --collected out/validation/collected --docs docs [--ladder docs/validation/ladder/data]
"""
import argparse
import pathlib
import sys
import warnings

import matplotlib
import pandas as pd

matplotlib.use("Agg")

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import figures_dynamics as dyn  # noqa: E402
import figures_morphology as morph  # noqa: E402
import figures_temperature  # noqa: E402
import report_scale  # noqa: E402
import report_series  # noqa: E402
from crater_client import fits  # noqa: E402
from figure_style import ERROR_BARS, register_packings  # noqa: E402
from report_text import Report, pm, readings  # noqa: E402
from validation_data import HEIGHT, SETTLING_FRICTION, Collected, by_packing, censored, definition, has_column, \
    loosest, packing_label, peak_column, point_stats, uncensored_times, with_enough_heights  # noqa: E402
from verdicts import FAILS, PENDING, Clause, Estimate, difference, in_band, over_beds, per_bed, per_bed_power_law, positive, ratio, \
    worst_of  # noqa: E402

# μ_rep when the engine's own angle of repose has not been measured: the value the paper's
# Katsuragi constants imply (PHYSICS.md, "Correlations").
PAPER_MU_REP = 0.6
SUMMARY_COLUMNS = ["penetration_depth_m", "crater_diameter_m", "crater_diameter_zero_m", "stopping_time_s",
                   "stopping_time_90_s", "peak_acceleration_g", "rebound_m", "packing_fraction", "H_m",
                   "impact_speed_m_s"]
POINT = [SETTLING_FRICTION, HEIGHT]


def repose_friction(docs):
    """(μ_rep, its source): the engine's measured angle of repose if there is one."""
    path = docs / "validation" / "angle_of_repose.csv"
    if path.exists():
        table = pd.read_csv(path)
        return float(table["mu"].mean()), f"the engine's angle of repose ({len(table)} piles, docs/validation/angle_of_repose.md)"
    return PAPER_MU_REP, "the paper's Katsuragi constants (the engine's angle of repose not measured yet)"


def extremes(runs):
    """(loosest, densest) packings' runs at the drop heights both have, and their labels."""
    packings = list(by_packing(runs))
    (l_label, loose), (d_label, dense) = packings[0], packings[-1]
    common = set(loose[HEIGHT]) & set(dense[HEIGHT])
    return (l_label, loose[loose[HEIGHT].isin(common)]), (d_label, dense[dense[HEIGHT].isin(common)])


# Result 1's exponent under each crater-diameter definition the results carry (docs/engine.md),
# over all heights and over h ≥ 5 cm (where the crater is deeper than a grain on every bed).
DIAMETER_DEFINITIONS = (("crater_diameter_bounded_m", "D_c, bounded crest"),
                        ("crater_diameter_m", "D_c, crest out to the wall"),
                        ("crater_diameter_zero_m", "D_0, initial surface"),
                        ("crater_diameter_zero_far_field_m", "D_0, far-field final surface"))


def diameter_sensitivity(runs):
    """b of D ∝ H^b per packing for each diameter definition, all heights and h ≥ 0.05 m."""
    parts = []
    for column, words in DIAMETER_DEFINITIONS:
        if not has_column(runs, column):
            continue
        fits_text = []
        for label, group in by_packing(runs):
            valid = group.assign(**{column: group[column].where(group[column] > 0)})
            every = per_bed_power_law(valid, HEIGHT, "H_m", column)[0]
            high = per_bed_power_law(valid[valid[HEIGHT] >= 0.05], HEIGHT, "H_m", column)[0]
            fits_text.append(f"{label}: {pm(every.value, every.half)} (h ≥ 5 cm: {pm(high.value, high.half)})")
        parts.append(f"{words} (`{column}`): " + ", ".join(fits_text))
    return parts


def morphology(report, runs, mu_rep):
    d_col, d_words = definition(runs, "crater_diameter")
    morph.crater_diameter(runs, d_col, mu_rep, report.figures)
    b_all, _ = per_bed_power_law(runs, POINT, "H_m", d_col)
    per_phi = {label: per_bed_power_law(g, HEIGHT, "H_m", d_col)[0] for label, g in by_packing(runs)}
    clauses = [in_band("D_c ∝ H^b, b = 1/4", "b within ±0.05 of 0.25", b_all, 0.20, 0.30,
                       f"b = {b_all.text()} (each bed index fitted over all φ)")]
    if len(per_phi) >= 2:
        (l_label, loose), (d_label, dense) = extremes(runs)
        db = difference(per_phi[d_label], per_phi[l_label])
        clauses.append(in_band("b independent of φ", "densest − loosest b within ±0.05", db, -0.05, 0.05,
                               f"Δb = {db.text()}"))
        r = ratio(over_beds(dense, d_col), over_beds(loose, d_col))
        clauses.append(in_band("one curve for all φ", "D_c densest/loosest at the same h within 10 % of 1", r, 0.9, 1.1,
                               f"ratio {r.text()}"))
    text = "; ".join(f"{label}: b = {e.text()}" for label, e in per_phi.items())
    report.row(1, "D_c ∝ H^b, independent of φ", "b = 1/4, one curve for all φ",
               f"b = {pm(b_all.value, b_all.half)} ({'; '.join(f'{k}: {pm(e.value, e.half)}' for k, e in per_phi.items())})",
               clauses)
    report.section("1. Crater diameter against the drop distance", "crater_diameter_vs_H.png",
                   f"D_c here: {d_words}. Fits D_c = A H^b, one per bed: {text}. Uehara's line uses μ_rep = {mu_rep:.2f}; "
                   f"the grey line is H^{{1/4}} through the data's middle. {ERROR_BARS}.\n\n"
                   "Sensitivity of b to the diameter's definition (95 %, 3 beds, one fit each): "
                   + "; ".join(diameter_sensitivity(runs)) + ".\n\n" + report.clause_list(1))
    morph.depth_and_crater_vs_speed(runs, d_col, report.figures)
    report.section("", "depth_crater_vs_Vp.png", "δ and D_c against V_p on log axes over every drop height; the "
                   "dotted lines are δ ∝ V_p and D_c ∝ V_p^{1/2} (H^{1/4}) through the loosest beds' lowest point, so a "
                   "bend in δ(V_p) shows against them.")


def collapse_per_bed(runs):
    """The collapse exponent n fitted to each bed index (one bed per packing, impact points
    averaged): its spread over the bed indices is n's uncertainty."""
    values = []
    for _, bed in runs.groupby("seed"):
        pts = bed.groupby(POINT)[["penetration_depth_m", "packing_fraction", "H_m"]].mean().dropna()
        if pts.index.get_level_values(0).nunique() >= 2 and len(pts) >= 4:
            with warnings.catch_warnings():  # one value per point: no bootstrap wanted here
                warnings.simplefilter("ignore")
                values.append(fits.fit_collapse_exponent(pts["penetration_depth_m"], pts["packing_fraction"],
                                                         pts["H_m"], n_boot=2).n)
    return per_bed(values, f"{len(values)} bed indices, one fit each")


def depth(report, runs, mu_rep):
    morph.depth(runs, mu_rep, report.figures)
    clauses = []
    per_phi = {}
    for label, g in by_packing(runs):
        per_phi[label] = per_bed_power_law(g, HEIGHT, "H_m", "penetration_depth_m")[0]
        clauses.append(positive(f"δ grows with H ({label})", "exponent of δ ∝ H^b above 0", per_phi[label],
                                f"b = {per_phi[label].text()}"))
    if len(per_phi) >= 2:
        (_, loose), (_, dense) = extremes(runs)
        d = difference(over_beds(loose, "penetration_depth_m"), over_beds(dense, "penetration_depth_m"))
        clauses.append(positive("δ depends on φ: smaller on denser beds", "loosest − densest δ above 0", d,
                                f"Δδ = {d.text(unit=' mm', scale=1e3)}"))
    n = collapse_per_bed(runs)
    clauses.append(in_band("δ φ^n collapses with n = 9/2", "n within ±0.5 of 4.5 (the paper: 4.74 slightly better)",
                           n, 4.0, 5.0, f"n = {n.text()}"))
    morph.collapse(runs, n.value, report.figures)
    report.row(2, "δ grows with H, depends on φ; δ φ^n collapses", "n = 9/2 (4.74 slightly better)",
               f"n = {pm(n.value, n.half)}; " + "; ".join(f"{k}: δ ∝ H^{pm(e.value, e.half)}" for k, e in per_phi.items()),
               clauses)
    report.section("2. Penetration depth, and the δ φ^n collapse", "depth_vs_H_and_Vp.png", f"{ERROR_BARS}.")
    report.section("", "depth_collapse.png", f"Left δ φ^{{9/2}} (the paper's n), right δ φ^n at the fitted n = "
                   f"{n.text()}, which minimises the scatter about one power law in H.\n\n" + report.clause_list(2))


def deceleration(report, collected, runs):
    """Result 3: a_y,peak against V_p², linear and higher for denser beds; its window sensitivity."""
    curves = dyn.series_by_height(collected, runs)
    peak = peak_column(runs, 100)
    runs = runs.assign(v2=runs["impact_speed_m_s"] ** 2)
    clauses, text = [], []
    for label, g in by_packing(runs):
        e = per_bed_power_law(g, HEIGHT, "v2", peak)[0]
        clauses.append(in_band(f"a_y,peak ∝ V_p² ({label})", "exponent of a_y,peak against V_p² within ±0.1 of 1",
                               e, 0.9, 1.1, f"exponent {e.text()}"))
        text.append(f"{label}: ∝ (V_p²)^{pm(e.value, e.half)}")
    if len(clauses) >= 2:
        (_, loose), (_, dense) = extremes(runs)
        d = difference(over_beds(dense, peak), over_beds(loose, peak))
        clauses.append(positive("a_y,peak higher for denser beds", "densest − loosest a_y,peak above 0", d,
                                f"Δa_y,peak = {d.text(unit=' g')}"))
    sensitivity = []
    for window in (50, 100, 200):
        column = peak_column(runs, window)
        if column:
            e = "; ".join(f"{label}: {pm(x.value, x.half)}" for label, g in by_packing(runs)
                          for x in [per_bed_power_law(g, HEIGHT, "v2", column)[0]])
            sensitivity.append(f"{window} µs window (`{column}`): exponent {e}")
    dyn.deceleration(curves, runs, peak, report.figures)
    report.row(3, "a_y,peak grows with V_p² and with φ", "peak ∝ V_p², higher for denser beds", "; ".join(text), clauses)
    report.section("3. Deceleration", "deceleration.png",
                   f"a_y(t) on a symmetric-log axis (linear within ±2 g, so the stop and the sign inversion show), one "
                   f"curve per h: the loosest beds' first bed, struck on the axis. a_y,peak: `{peak}`. {ERROR_BARS}.\n\n"
                   "Sensitivity to the averaging window: " + ("; ".join(sensitivity) if len(sensitivity) > 1 else
                   "only one window in these results (the 50/100/200 µs fields are newer)") + ".\n\n" + report.clause_list(3))
    return curves


def drag(report, collected, runs):
    """Result 4: d₁ of Katsuragi's drag fitted to each loosest bed's runs."""
    loose = loosest(runs)
    m_p = runs["projectile_mass_kg"].iloc[0]
    per_bed_fits, drawn = dyn.inertial_drag_per_bed(collected, loose, m_p, report.figures)
    d1 = per_bed([f.d1 for f in per_bed_fits.values()], f"{len(per_bed_fits)} beds, one fit each")
    kappa = per_bed([f.kappa for f in per_bed_fits.values()], d1.what)
    clause = in_band("a_y,inertial = V²/d₁ with Katsuragi's d₁ = 0.0189 m", "d₁ within 10 % of 0.0189 m",
                     d1, 0.9 * dyn.PAPER_D1, 1.1 * dyn.PAPER_D1, f"d₁ = {d1.text(unit=' m', digits=2)}")
    report.row(4, "a_y,inertial against V² follows Katsuragi (φ = 0.554)", "d₁ = 0.0189 m, κ = 37.6 kg/s²",
               f"d₁ = {pm(d1.value, d1.half)} m, κ = {pm(kappa.value, kappa.half)} kg/s² (not a clause: the paper "
               "used Katsuragi's κ)", [clause])
    report.section("4. Inertial drag", "inertial_drag.png",
                   f"The loosest beds; a_y,inertial with the paper's κ; the dots are {drawn}; the solid line is "
                   f"V²/d₁ at the fitted d₁ (mean of the per-bed fits), the dashed Katsuragi's.\n\n" + report.clause_list(4))


def stopping(report, runs):
    """Result 5: t_c ≈ t_o at every V_p ≥ 0.99 m/s, per packing; censored t_c left out."""
    flag, rule = censored(runs)
    clean = uncensored_times(runs)
    t_o = dyn.stopping_time(runs, flag, runs["projectile_diameter_m"].iloc[0], report.figures)
    clauses, lines = [], []
    for _, g in by_packing(clean[clean["impact_speed_m_s"] >= dyn.FAST_IMPACT]):
        label = packing_label(runs, g[SETTLING_FRICTION].iloc[0])  # the label of all the packing's beds
        checks = []
        for h, at in g.groupby(HEIGHT):
            e = over_beds(at, "stopping_time_s")
            if e.n == 0:  # every run censored: t_c ≥ the shortest bound, which can only fail the clause
                bound = runs.loc[at.index, "stopping_time_s"].min()
                measured = f"h = {h:g}: t_c ≥ {1e3 * bound:.0f} ms (censored)"
                checks.append(Clause("", "", measured, FAILS, "its lower bound exceeds the band") if bound > 1.3 * t_o
                              else Clause("", "", measured, PENDING, "censored: a lower bound inside the band"))
            else:
                checks.append(in_band("", "", e, 0.7 * t_o, 1.3 * t_o, f"h = {h:g}: {e.text(unit=' ms', scale=1e3)}"))
        clauses.append(worst_of(f"t_c ≈ t_o at every V_p ≥ 0.99 m/s ({label})", "each height's t_c within 30 % of t_o",
                                checks))
        means = g.groupby(HEIGHT)["stopping_time_s"].mean().dropna()
        lines.append(f"{label}: t_c by height {means.min() * 1e3:.0f}–{means.max() * 1e3:.0f} ms" if len(means) else
                     f"{label}: every t_c censored")
    report.row(5, "t_c nearly independent of V_p (≥ 0.99 m/s), ≈ t_o", f"t_o = {1e3 * t_o:.1f} ms",
               "; ".join(lines) or "pending", clauses)
    n_censored = int(flag.sum())
    report.section("5. Stopping time", "stopping_time.png",
                   f"t_c: first zero of V_y; t_90: 90 % of the final depth. Censored t_c ({rule}): {n_censored} of "
                   f"{len(runs)} runs, drawn as open triangles at their lower bound and left out of every mean. "
                   f"{ERROR_BARS}.\n\n" + report.clause_list(5))


def temperature(report, collected, runs, curves):
    """Result 6: θ dies below the projectile first (each loosest bed at the top height); the
    rebound grows with H."""
    dyn.velocity_and_rebound(curves, runs, report.figures)
    report.section("5-6. V_y and the rebound", "velocity_rebound.png",
                   f"V_y(t): the loosest beds' first bed, on the axis. {ERROR_BARS}.")
    loose = loosest(runs)
    top = loose[HEIGHT].max()
    fractions, picked = figures_temperature.temperature_per_bed(collected, loose[loose[HEIGHT] == top],
                                                runs["projectile_diameter_m"].iloc[0], report.figures)
    f = per_bed(list(fractions.values()), f"{len(fractions)} beds, on the axis")
    c1 = positive("θ → 0 below the projectile before above it", "fraction of frames of 0.6–1 t_c with θ below < θ "
                  "behind, minus 1/2, above 0", Estimate(f.value - 0.5, f.se, f.n, f.what), f"fraction {f.text()}")
    low = loose[HEIGHT].min()
    bed_rise = [bed.loc[bed[HEIGHT] == top, "rebound_m"].mean() - bed.loc[bed[HEIGHT] == low, "rebound_m"].mean()
                for _, bed in loose.groupby("seed")]
    rise = per_bed(bed_rise, f"{len(bed_rise)} beds")
    c2 = positive("Δy_rebound grows with H (loosest beds)", f"Δy_rebound at h = {top:g} m minus at {low:g} m above 0",
                  rise, f"rise {rise.text(unit=' mm', scale=1e3)}")
    report.row(6, "θ → 0 below the projectile before above it; Δy_rebound grows with H", "de-fluidised region below first",
               f"θ below < θ behind in {pm(100 * f.value, 100 * f.half)} % of late frames", [c1, c2])
    if picked:
        report.section(f"6. Granular temperature (h = {top:g} m, loosest beds)", "temperature_slices.png", picked)
    report.section("", "temperature_below_above.png", "Mean θ of the slice cells in front of the projectile (within one D_p "
                   "below its bottom, D_p/2 of its axis) and behind it (above its centre, within 1.5 D_p of its axis: the "
                   "crater's walls), cells with ≥ 3 grains; the first bed.\n\n" + report.clause_list(6))


def ladder_runs(collected, ladder_dir, k3, k4):
    """The ladder's runs: k = 3's from the height study, k = 4's scale check, and the finer rungs'
    studies (deploy/studies/ladder_*.json) when `ladder_dir` has them."""
    parts = [k3, k4]
    if ladder_dir is not None and ladder_dir.exists():
        rungs = Collected(ladder_dir)
        parts += [rungs.runs(path.name[:-len("_runs.csv")]) for path in sorted(ladder_dir.glob("ladder_*_runs.csv"))]
    parts = [p for p in parts if len(p)]
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame()


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--collected", type=pathlib.Path, required=True)
    parser.add_argument("--docs", type=pathlib.Path, required=True)
    parser.add_argument("--readings", type=pathlib.Path, default=pathlib.Path(__file__).resolve().parent / "readings.md",
                        help="the hand-written reading of each result (default: readings.md beside this script)")
    parser.add_argument("--ladder", type=pathlib.Path, default=None,
                        help="the grain-size ladder's collected runs (deploy/ladder/run_ladder.sh's archive)")
    args = parser.parse_args()
    collected = Collected(args.collected)
    report = Report(args.docs, readings=readings(args.readings))
    mu_rep, source = repose_friction(args.docs)
    report.note(f"μ_rep = {mu_rep:.2f} in the correlations, from {source}.")
    height = collected.runs("validation_height_packing")
    report.progress({stem: collected.members(stem) for stem in report_series.STEMS})
    if len(height):
        register_packings(height[SETTLING_FRICTION])
    height, under_way = with_enough_heights(height) if len(height) else (height, [])
    if under_way:
        report.note("Not yet in the figures (fewer than 3 drop heights finished): the beds settled at "
                    + ", ".join(f"μ = {mu:g}" for mu in under_way) + ".")
    if len(height):
        report.note(report_series.packing_note(height))
        report.table("height_packing_points", point_stats(uncensored_times(height), POINT, SUMMARY_COLUMNS))
        morphology(report, height, mu_rep)
        depth(report, height, mu_rep)
        curves = deceleration(report, collected, height)
        drag(report, collected, height)
        stopping(report, height)
        temperature(report, collected, height, curves)
    report_series.friction(report, collected, collected.runs("validation_friction"),
                           collected.members("validation_friction"))
    spin_runs = collected.runs("validation_spin")
    if len(spin_runs) and len(height):
        report_series.spin(report, collected, spin_runs, height)
    report_series.projectile(report, collected.runs("validation_projectile"), mu_rep)
    k4 = collected.runs("validation_scale")
    if len(k4) and len(height):
        report_series.scale(report, height, k4, SUMMARY_COLUMNS)
    ladder = ladder_runs(collected, args.ladder, height, k4)
    if report_scale.has_rungs(ladder):
        report_scale.scale_section(report, ladder, float(ladder["projectile_diameter_m"].iloc[0]))
    report.write()
    print(f"wrote {report.path}")


if __name__ == "__main__":
    main()
