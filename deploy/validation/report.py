#!/usr/bin/python3
"""Writes docs/validation.md, its figures (PNG) and tables (CSV) under docs/validation/ from the
runs run_studies.py collected. Whatever has not finished yet is marked pending, so the report
can be written at any point of the reproduction (deploy/validation/reproduce.sh --no-wait).

usage: report.py --collected out/validation/collected --docs docs
"""
import argparse
import pathlib
import sys

import matplotlib
import pandas as pd

matplotlib.use("Agg")

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import figures_dynamics as dyn  # noqa: E402
import figures_friction_spin as fs  # noqa: E402
import figures_morphology as morph  # noqa: E402
from report_text import Report, pm, readings, verdict_exponent, verdict_ratio, worst  # noqa: E402
from validation_data import HEIGHT, SETTLING_FRICTION, Collected, first_replica, loosest, point_stats, \
    with_enough_heights  # noqa: E402

# μ_rep when the engine's own angle of repose has not been measured: the value the paper's
# Katsuragi constants imply (PHYSICS.md, "Correlations").
PAPER_MU_REP = 0.6
# The largest spin of the paper's figure 12 (K_ω/K_v about y), where result 8's changes are read.
PAPER_TOP_SPIN = 2.0
SUMMARY_COLUMNS = ["penetration_depth_m", "crater_diameter_m", "crater_diameter_zero_m", "stopping_time_s",
                   "stopping_time_90_s", "peak_acceleration_g", "rebound_m", "packing_fraction", "H_m",
                   "impact_speed_m_s"]


def repose_friction(docs):
    """(μ_rep, its source): the engine's measured angle of repose if there is one."""
    path = docs / "validation" / "angle_of_repose.csv"
    if path.exists():
        table = pd.read_csv(path)
        return float(table["mu"].mean()), f"the engine's angle of repose ({len(table)} piles, docs/validation/angle_of_repose.md)"
    return PAPER_MU_REP, "the paper's Katsuragi constants (the engine's angle of repose not measured yet)"


def morphology(report, runs, mu_rep):
    fits_d = morph.crater_diameter(runs, mu_rep, report.figures)
    fits_delta = morph.depth(runs, mu_rep, report.figures)
    pooled = fits_d["all φ"]
    per_phi = "; ".join(f"{label}: b = {pm(f.exponent, f.exponent_sigma)}" for label, f in fits_d.items())
    report.row(1, "D_c ∝ H^b, independent of φ", "b = 1/4, one curve for all φ", f"b = {pm(pooled.exponent, pooled.exponent_sigma)} ({per_phi})",
               verdict_exponent(pooled.exponent, pooled.exponent_sigma, 0.25))
    report.section("1. Crater diameter against the drop distance", "crater_diameter_vs_H.png",
                   f"Fits D_c = A H^b per φ and over all beds: {per_phi}. Uehara's line uses μ_rep = {mu_rep:.2f}.")
    collapse = morph.collapse(runs, report.figures)
    per_phi = "; ".join(f"{label}: δ ∝ H^{pm(f.exponent, f.exponent_sigma)}" for label, f in fits_delta.items())
    report.row(2, "δ grows with H, depends on φ; δ φ^n collapses", "n = 9/2 (4.74 slightly better)",
               f"n = {pm(collapse.n, collapse.n_sigma)}; {per_phi}",
               verdict_exponent(collapse.n, collapse.n_sigma, 4.5))
    report.section("2. Penetration depth, and the δ φ^n collapse", "depth_vs_H_and_Vp.png",
                   f"{per_phi}.")
    report.section("", "depth_collapse.png", f"n = {pm(collapse.n, collapse.n_sigma)} minimises the scatter of "
                   "δ φ^n about one power law in H (uncertainty: bootstrap over replicas).")


def dynamics(report, collected, runs):
    curves = dyn.series_by_height(collected, runs)
    slopes = dyn.deceleration(curves, runs, report.figures)
    grows = all(s > 2 * e for s, e in slopes.values()) if slopes else False
    report.row(3, "a_y,peak grows with V_p² and with φ", "peak ∝ V_p², higher for denser beds",
               "; ".join(f"{k}: slope {pm(s, e)} g s²/m²" for k, (s, e) in slopes.items()),
               "reproduced" if grows else "pending" if not slopes else "partly")
    report.section("3. Deceleration", "deceleration.png", "a_y,peak: window-averaged peak (outputs.acceleration_window).")
    m_p = runs["projectile_mass_kg"].iloc[0]
    drag = dyn.inertial_drag(curves, m_p, report.figures)
    if drag is not None:
        report.row(4, "a_y,inertial against V² follows Katsuragi (φ = 0.554)", "d₁ = 0.0189 m, κ = 37.6 kg/s²",
                   f"d₁ = {pm(drag.d1, drag.d1_sigma_boot)} m, κ = {pm(drag.kappa, drag.kappa_sigma_boot)} kg/s² "
                   f"(bootstrap over {drag.n_runs} runs)",
                   "reproduced" if abs(drag.d1 - dyn.PAPER_D1) < 2 * drag.d1_sigma_boot + 0.1 * dyn.PAPER_D1 else "partly")
    report.section("4. Inertial drag", "inertial_drag.png", "Our loosest beds; the paper's κ in a_y,inertial.")
    t_o, per_packing = dyn.stopping_time(runs, runs["projectile_diameter_m"].iloc[0], report.figures)
    # "Nearly independent of V_p, close to t_o": every height's mean t_c within 30 % of t_o.
    close = [all(abs(t - t_o) < 0.3 * t_o for t in p.by_height) for p in per_packing]
    report.row(5, "t_c nearly independent of V_p (≥ 0.99 m/s), ≈ t_o", f"t_o = {1e3 * t_o:.1f} ms",
               "; ".join(f"{p.label}: t_c = {pm(1e3 * p.mean, 1e3 * p.se)} ms ({p.runs} runs; by height "
                         f"{min(p.by_height) * 1e3:.0f}–{max(p.by_height) * 1e3:.0f} ms)" for p in per_packing)
               or "pending",
               "pending" if not close else "reproduced" if all(close) else "partly" if any(close) else "not")
    report.section("5. Stopping time", "stopping_time.png", "t_c: first zero of V_y; t_90: 90 % of the final depth.")
    dyn.velocity_and_rebound(curves, runs, report.figures)
    report.section("5-6. V_y and the rebound", "velocity_rebound.png", "")
    return curves


def temperature(report, collected, runs, curves):
    top = max(curves) if curves else None
    if top is None:
        return
    row = first_replica(loosest(runs))
    job = row[row[HEIGHT] == top]["job_id"].iloc[0]
    late = dyn.temperature(collected.result(job), curves[top], runs["projectile_diameter_m"].iloc[0], report.figures)
    below_first = len(late) > 0 and (late[:, 1] < late[:, 2]).mean() > 0.5
    report.row(6, "θ → 0 below the projectile before above it (rebound)", "de-fluidised region below first",
               f"θ below < θ behind in {int((late[:, 1] < late[:, 2]).sum())} of {len(late)} frames of 0.6–1 t_c" if len(late) else "no late frames",
               "reproduced" if below_first else "not")
    report.section(f"6. Granular temperature (h = {top:g} m, loosest beds)", "temperature_slices.png", "")
    report.section("", "temperature_below_above.png", "Mean θ of the slice cells in front of the projectile (within one D_p below its bottom, D_p/2 of its axis) "
                   "and behind it (above its centre, within 1.5 D_p of its axis: the crater's walls, as the crater stays open "
                   "above the projectile), cells with ≥ 3 grains.")


def friction(report, collected, runs):
    ratios, fit, rebound = fs.friction_cases(collected, runs, report.figures)

    def crater(r):
        value = r["crater_diameter_m"]
        return "D_c: no crater found" if value[0] == 0.0 else f"D_c ×{pm(*value)}"

    text = "; ".join(f"h = {h:g} m: δ ×{pm(*r['penetration_depth_m'])}, {crater(r)}, "
                     f"t_90 ×{pm(*r[fs.FRICTION_TIMES])}" for h, r in ratios.items())
    if rebound:
        text += f"; rebound without friction {pm(1e3 * rebound[0], 1e3 * rebound[1])} mm"
    at = ratios.get(0.1) or next(iter(ratios.values()), None)
    verdict = "pending" if at is None else worst(
        [verdict_ratio(*at[name], paper, 0.35) for name, paper in
         (("penetration_depth_m", 4.0), ("crater_diameter_m", 1.5), (fs.FRICTION_TIMES, 4.0))])
    report.row(7, "frictionless: δ ~4×, D_c ~1.5×, t_c ~4×, no rebound", "~4×, ~1.5×, ~4× (t_c; here t_90, see §7)",
               text or "pending", verdict)
    report.section("7. Friction cases", "friction_cases.png",
                   text + (f". Without friction D_c ∝ H^{pm(fit.exponent, fit.exponent_sigma)}" if fit else "") +
                   ". Stopping is compared by t_90 (90 % of the final depth): without friction the projectile creeps on "
                   "and does not reach V_y = 0 before the stop rule's max_time, which t_c then is.")


def spin(report, collected, spin_runs, height_runs):
    no_spin = loosest(height_runs)[lambda r: r[HEIGHT] == 0.1]
    runs = fs.spin_table(spin_runs, no_spin)
    about_y, by_axis = fs.spin(collected, runs, report.figures)
    fs.crater_top_views(collected, runs, report.figures)
    base, top = about_y.iloc[0], about_y.iloc[-1]
    change = {n: fs.ratio(top, base, n) for n in ("penetration_depth_m", "crater_diameter_m")}
    # The paper's figures are for K_ω/K_v = 2: a smaller spin is no test of them yet.
    verdict = "pending" if top["ratio"] < PAPER_TOP_SPIN else worst(
        [verdict_ratio(*change["penetration_depth_m"], 1.4, 0.1), verdict_ratio(*change["crater_diameter_m"], 1.2, 0.1)])
    report.row(8, "spin (ω_y), K_ω/K_v 0 → 2: δ +40 %, D_c +20 %; rebound gone at 0.1", "+40 %, +20 %",
               f"K = {top['ratio']:g}: δ ×{pm(*change['penetration_depth_m'])}, D_c ×{pm(*change['crater_diameter_m'])}",
               verdict)
    report.section("8. Spin", "spin.png", "K_ω/K_v = 0 is the height study's h = 0.1 m point on the same beds.")
    report.section("", "spin_by_axis.png", "δ and D_c at K_ω/K_v = 1 for spin about x, y and z.")
    report.section("", "crater_top_views.png", "")
    report.table("spin_about_y", about_y)
    report.table("spin_by_axis", by_axis)


def scale(report, k3, k4):
    """What the grain scale costs: δ, D_c and a_y,peak at h = 0.1 m for k = 3 and k = 4."""
    loose3 = loosest(k3)[lambda r: r[HEIGHT] == 0.1].assign(k=3)
    both = point_stats(pd.concat([loose3, k4.assign(k=4)]), ["k"], SUMMARY_COLUMNS)
    report.table("scale", both)
    lines = [f"- k = {int(r['k'])} (n = {int(r['n'])}): δ = {pm(1e3 * r['penetration_depth_m_mean'], 1e3 * r['penetration_depth_m_se'])} mm, "
             f"D_c = {pm(1e3 * r['crater_diameter_m_mean'], 1e3 * r['crater_diameter_m_se'])} mm, "
             f"a_y,peak = {pm(r['peak_acceleration_g_mean'], r['peak_acceleration_g_se'])} g"
             for _, r in both.iterrows()]
    report.section("Scale: what coarser grains cost", None, "\n".join(lines))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--collected", type=pathlib.Path, required=True)
    parser.add_argument("--docs", type=pathlib.Path, required=True)
    parser.add_argument("--readings", type=pathlib.Path, default=pathlib.Path(__file__).resolve().parent / "readings.md",
                        help="the hand-written reading of each result (default: readings.md beside this script)")
    args = parser.parse_args()
    collected = Collected(args.collected)
    report = Report(args.docs, readings=readings(args.readings))
    mu_rep, source = repose_friction(args.docs)
    report.note(f"μ_rep = {mu_rep:.2f} in the correlations, from {source}.")
    height = collected.runs("validation_height_packing")
    report.progress({stem: collected.members(stem) for stem in
                     ("validation_height_packing", "validation_spin", "validation_friction", "validation_scale")})
    height, under_way = with_enough_heights(height)
    if under_way:
        report.note("Not yet in the figures (fewer than 3 drop heights finished): the beds settled at "
                    + ", ".join(f"μ = {mu:g}" for mu in under_way) + ".")
    if len(height):
        report.table("height_packing_points", point_stats(height, [SETTLING_FRICTION, HEIGHT], SUMMARY_COLUMNS))
        morphology(report, height, mu_rep)
        curves = dynamics(report, collected, height)
        temperature(report, collected, height, curves)
    friction_runs = collected.runs("validation_friction")
    if len(friction_runs):
        friction(report, collected, friction_runs)
    spin_runs = collected.runs("validation_spin")
    if len(spin_runs) and len(height):
        spin(report, collected, spin_runs, height)
    k4 = collected.runs("validation_scale")
    if len(k4) and len(height):
        scale(report, height, k4)
    report.write()
    print(f"wrote {report.path}")


if __name__ == "__main__":
    main()
