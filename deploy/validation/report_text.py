"""docs/validation.md as it is assembled: the summary table of the paper's results 1-8 at the
top, then one section per result with its figure, then the tables (CSV) it quotes."""
import dataclasses
import math
import pathlib
import re

import verdicts

RESULTS = {  # PHYSICS.md, "Results the paper reports"
    1: "D_c ∝ H^{1/4}, independent of φ",
    2: "δ grows with H, depends on φ; δ φ^{9/2} collapses",
    3: "a_y: peak after impact growing with V_p² and φ",
    4: "a_y,inertial against V² agrees with Katsuragi",
    5: "t_c nearly independent of V_p, close to t_o",
    6: "de-fluidised region below the projectile first; Δy_rebound grows with H",
    7: "frictionless grains: D_c ~1.5×, δ ~4×, t_c ~4×, no rebound",
    8: "spin: δ +40 %, D_c +20 % at K_ω/K_v = 2; rebound suppressed",
}

HOW = """## How the figures were made
`deploy/validation/reproduce.sh` (see the README) submits the study files
`deploy/studies/validation_*.json` to a local craterd, waits, collects every finished member's
summary and result file (`deploy/validation/run_studies.py`) and writes this page
(`deploy/validation/report.py`). The study files are written by
`deploy/validation/make_studies.py` from the scaled scenes `deploy/scenes/paper_k3.json` (the
figures) and `paper_k4.json` (the scale check): the paper's Table I sizes and counts scaled by
k (d × k, counts / k³), its 125 mm container and bed height, sand 1e8 Pa and a 2e10 Pa steel
projectile as the paper, D_p = 15 mm (the projectile series varies ρ_p and D_p). φ is set as in
the paper by the friction while settling (bed.settling_friction); the figures' φ is the bulk
value (away from the surface) unless said otherwise. The time step is 0.25 T_R, within noise of
0.09 T_R at h = 0.1 and 1 m on the same beds ([validation/time_step.md](validation/time_step.md)).
The laws and fits are `crater_client.scaling` and `crater_client.fits`
(docs/scaling_laws.md).

**Sampling and uncertainty.** Every study point is struck on several beds (bed seeds), each at
several impact points. Impact points on one bed share that bed and are not independent, so the
independent samples are the beds: the replicas of a bed are averaged first, then the mean and
its standard error se are taken over the n beds, and every interval quoted or drawn is the 95 %
interval ± t·se with Student's t for n − 1 degrees of freedom (t = 12.71, 4.30, 3.18, 2.78 for
n = 2, 3, 4, 5 beds). A fitted exponent or constant is fitted to each bed on its own and its
interval taken over the beds in the same way. Each number says what it includes
("3 beds × 2 impact points").

**The verdict rule** (`deploy/validation/verdicts.py`, applied by the report itself). Each of
the paper's results is a list of clauses, each with a tolerance stated in words (the paper's
"~"). A value clause holds when its value or 95 % interval reaches the tolerance band and fails
when it does not; a value outside the band whose interval is wider than the band is pending
(the data cannot resolve the band yet); with fewer than 3 beds an interval is not relied on: the value itself must be in the
band to hold, and one outside it that only its interval reaches is pending. A direction clause
("grows", "lower") holds when the whole 95 % interval is on the paper's side, fails when the
mean is on the other side, and is pending when the interval includes zero. A stopping time cut
off by the stop rule's max_time (censored) is a lower bound, never a data point: it is left out
of means and figures (drawn as an open marker) and can only fail a clause it already exceeds.
A result is **reproduced** when every clause holds, **partly** when some hold and some fail,
**not** when one fails and none holds, **pending** when none fails but some clause is pending (data
missing, or an interval too wide to decide yet).

**How the figures are drawn.** One colour per packing fraction in every figure (the palette of
`deploy/validation/figure_style.py`, keyed by the packing's rank, loosest first); every plotted
mean has its 95 % interval over beds; a time series is one replica, named in its caption or
title (the first bed, struck on the axis, unless said otherwise); a censored t_c is an open
triangle at its lower bound, a point without a crater a cross on the axis, never D_c = 0; log
axes where the paper's laws are power laws, with the literature's line or a guide of the law's
exponent (H^{1/4}, V_p², the paper's n = 9/2 beside the fitted n); a_y(t) on a symmetric-log
axis; Δy_rebound as Δy/D_p; the top views on a colour scale two-sloped about the initial
surface, up to the rim's height; a run the container's bottom decided is a lower bound (▿, ▾).

**The figures a referee's reading found wanting (issue 26), and what changed in each.**

| figure | what was wrong | what it shows now |
|---|---|---|
| friction_cases | "no crater" drawn as D_c = 0; cut-off t_c as data | no crater: a cross on the axis; censored t_c: open triangles, out of the means; D_c against the far-field final surface; runs at the bottom: lower bounds |
| crater_top_views | colour range −25…+15 mm hid the rim | the final surface seen from above (0.5 mm cells), two-slope scale up to the rim's height: the corona shows |
| deceleration | linear axis to 210 g; which replica unsaid | symmetric-log axis (linear within ±2 g) so the stop and the sign change show; the replica named; a_y,peak against V_p² on log axes with a V_p² guide |
| stopping_time | one φ two colours; t_90 without error bars | one palette keyed by φ in every figure; t_90 with 95 % intervals; censored t_c open |
| depth_collapse | only the fitted n | δ φ^{9/2} (the paper's n) beside δ φ^n at the fitted n |
| temperature_slices | no projectile; no a_y/g panel | the projectile drawn; an a_y/g panel marking the slices' instants; the cells stay the run's 9 mm (3–4 grains of k = 3 across: finer cells would hold too few grains for a local mean velocity) |
| inertial_drag | no fitted line | the fitted V²/d₁ beside Katsuragi's |
| spin | Δy in mm | Δy_rebound/D_p, as the paper and velocity_rebound |
| spin_by_axis | K = 1 only | δ and D_c against K_ω/K_v for each axis (x and z at K = 1 and 2) |
| crater_diameter_vs_H | no H^{1/4} guide; awkward ticks | the H^{1/4} guide beside Uehara's line; log ticks in mm |
"""


def readings(path):
    """The hand-written reading of each result ({number: text}) from `path`, a Markdown file with
    one "## N" heading per result; empty if there is none. The figures, numbers and verdicts are
    computed; why crater differs from the paper where it does is a person's reading of them."""
    if not path.exists():
        return {}
    found, number = {}, None
    for line in path.read_text().splitlines():
        heading = re.match(r"^## (\d+)\s*$", line)
        if heading:
            number = int(heading.group(1))
            found[number] = []
        elif number is not None:
            found[number].append(line)
    texts = {n: "\n".join(lines).strip() for n, lines in found.items()}
    return {n: text for n, text in texts.items() if text}


def fmt(value, digits=3):
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "—"
    return f"{value:.{digits}g}"


def pm(value, error, digits=2):
    """"v ± e" with the error to `digits` significant figures and the value to the same place."""
    if error is None or math.isnan(error) or error <= 1e-6 * abs(value):
        return fmt(value, 4)
    place = max(0, digits - 1 - int(math.floor(math.log10(abs(error)))))
    return f"{value:.{place}f} ± {error:.{place}f}"


@dataclasses.dataclass
class Report:
    docs: pathlib.Path
    rows: dict = dataclasses.field(default_factory=dict)
    parts: list = dataclasses.field(default_factory=list)
    notes: list = dataclasses.field(default_factory=list)
    readings: dict = dataclasses.field(default_factory=dict)
    clauses: dict = dataclasses.field(default_factory=dict)

    def __post_init__(self):
        self.figures = self.docs / "validation"
        self.figures.mkdir(parents=True, exist_ok=True)
        self.path = self.docs / "validation.md"

    def row(self, number, result, paper, crater, clauses):
        """Result `number`'s row; its verdict is the rule's (verdicts.verdict) on `clauses`,
        which the result's section lists one by one."""
        self.rows[number] = (result, paper, crater, verdicts.summary(clauses), verdicts.verdict(clauses))
        self.clauses[number] = clauses

    def clause_list(self, number):
        """The clauses of result `number` as a Markdown list (for its section)."""
        clauses = self.clauses.get(number, [])
        if not clauses:
            return ""
        return (f"Clauses of result {number} (verdict: **{verdicts.verdict(clauses)}**):\n\n"
                + "\n".join(f"- {c.line()}" for c in clauses))

    def section(self, title, figure, text):
        lines = [f"## {title}"] if title else []
        if figure and (self.figures / figure).exists():
            lines.append(f"![{figure}](validation/{figure})")
        if text:
            lines.append(text)
        self.parts.append("\n\n".join(lines))

    def table(self, name, frame):
        frame.to_csv(self.figures / f"{name}.csv", index=False)
        self.parts.append(f"Table: [`validation/{name}.csv`](validation/{name}.csv)")

    def note(self, text):
        self.notes.append(text)

    def progress(self, members):
        lines = []
        for stem, table in members.items():
            if len(table):
                done = int((table["state"] == "SUCCEEDED").sum())
                lines.append(f"{stem}: {done} of {len(table)} members finished")
            else:
                lines.append(f"{stem}: not submitted yet")
        self.notes.append("Progress: " + "; ".join(lines) + ".")

    def summary_table(self):
        lines = ["| # | result (paper) | paper | crater | clauses | verdict |", "|---|---|---|---|---|---|"]
        for number, text in RESULTS.items():
            result, paper, crater, clauses, verdict = self.rows.get(number, (text, "", "pending", "no data", "pending"))
            lines.append(f"| {number} | {result} | {paper} | {crater} | {clauses} | {verdict} |")
        return "\n".join(lines)

    def readings_part(self):
        """The hand-written readings, result by result (deploy/validation/readings.md)."""
        if not self.readings:
            return []
        lines = ["## Reading the verdicts",
                 "Written by hand from the figures below (deploy/validation/readings.md); the numbers in the "
                 "table above are recomputed each time the report is."]
        lines += [f"**{n}. {RESULTS.get(n, '')}** {text}{self.disagreement(n, text)}"
                  for n, text in sorted(self.readings.items())]
        return ["\n\n".join(lines)]

    def disagreement(self, number, text):
        """A note when a reading names something not reproduced while the rule finds every clause
        holding (issue 26: result 8's table said "reproduced" beside such a reading), or calls
        the result reproduced while a clause fails: then the reading predates these numbers."""
        verdict = self.rows.get(number, (None,) * 5)[4]
        says_not = re.search(r"\bnot reproduced\b", text) is not None
        if verdict == "reproduced" and says_not:
            return (" *(This reading names something not reproduced, yet every clause above holds: the reading "
                    "predates these numbers.)*")
        if verdict in ("partly", "not") and not says_not and re.search(r"\breproduces\b|\breproduced\b", text):
            return (f" *(The rule's verdict is \"{verdict}\": see the failed clauses in section {number}; the reading "
                    "predates these numbers or reads them more kindly.)*")
        return ""

    def write(self):
        text = ["# Validation: the paper's study reproduced (Carvalho, Lima & Franklin, PRE 107, 044901)",
                "\n\n".join(self.notes), self.summary_table()] + self.readings_part() + [HOW] + self.parts
        self.path.write_text("\n\n".join(text) + "\n")
