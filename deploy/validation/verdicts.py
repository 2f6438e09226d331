"""The verdict rule, written down once and applied by the report to every result.

Each of the paper's results is a list of clauses (result 8: "δ +40 % at K = 2", "D_c +20 %",
"rebound suppressed at K ≥ 0.1", "t_c grows slightly"). A clause is evaluated to
holds / fails / pending with the numbers it was decided on:

- Sampling: the independent samples are the beds (distinct `seed`s); the impact points struck
  on one bed are not independent of each other, so the replicas of a bed are averaged first,
  then the mean and its standard error are taken over the beds, and the 95 % interval is
  ± t·se with Student's t for n − 1 degrees of freedom (n = 3 beds: t = 4.30).
  A fitted exponent or constant is fitted to each bed on its own and treated the same way.
- A value clause (the paper's "~4×", "b = 1/4") states a tolerance band in words; it holds when
  the value or its 95 % interval reaches the band, fails when it does not. An interval wider
  than the band itself decides nothing: a value outside the band with such an interval is
  pending. With fewer than 3 beds the interval is not relied on: the value itself must lie in
  the band to hold, and a value outside it whose interval reaches the band is pending.
- A direction clause ("grows with H", "lower than about y") holds when the whole 95 % interval
  of the difference is on the paper's side, fails when the mean is on the other side, and is
  pending when the interval straddles zero (the data cannot tell yet).
- A result is "reproduced" when every clause holds, "partly" when some hold and some fail,
  "not" when one fails and none holds, "pending" when none fails but some are still pending.
"""
import dataclasses
import math

import numpy as np

# Student's t at 97.5 % (two-sided 95 %) for 1..30 degrees of freedom; beyond, the normal 1.96
# is within 4 %. Tabulated so the report needs numpy only.
_T975 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145,
         2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048,
         2.045, 2.042]
MIN_BEDS = 3
HOLDS, FAILS, PENDING = "holds", "fails", "pending"


def t_factor(n):
    """Student's t (95 %, two-sided) for n independent samples (n − 1 degrees of freedom)."""
    if n < 2:
        return math.nan
    return _T975[n - 2] if n - 1 <= len(_T975) else 1.96


@dataclasses.dataclass
class Estimate:
    """A value over n independent beds: mean, standard error over the beds, t-factor; `what`
    says what the spread includes (e.g. "3 beds × 2 impact points")."""
    value: float
    se: float
    n: int
    what: str = ""

    @property
    def t(self):
        return t_factor(self.n)

    @property
    def half(self):
        """Half-width of the 95 % interval (NaN with one bed)."""
        return self.t * self.se if self.n >= 2 else math.nan

    def scaled(self, k):
        return Estimate(k * self.value, abs(k) * self.se, self.n, self.what)

    def text(self, digits=2, unit="", scale=1.0):
        from report_text import pm
        v, h = scale * self.value, scale * self.half
        body = pm(v, h, digits) if not math.isnan(h) else f"{v:.3g}"
        return f"{body}{unit} (95 %, {self.what})" if self.what else f"{body}{unit}"


def describe_sampling(runs):
    """"3 beds × 2 impact points": what a standard error over `runs`' beds includes."""
    beds = runs["seed"].nunique()
    points = runs.groupby("seed").apply(lambda g: len(g[["impact_x_m", "impact_z_m"]].drop_duplicates())).max() \
        if "impact_x_m" in runs else 1
    return f"{beds} bed{'s' if beds != 1 else ''} × {int(points)} impact point{'s' if points != 1 else ''}"


def over_beds(runs, column):
    """The Estimate of `column` over the beds of `runs`: replicas of a bed averaged first."""
    values = runs.dropna(subset=[column])
    per_bed = values.groupby("seed")[column].mean().to_numpy(dtype=float)
    n = len(per_bed)
    if n == 0:
        return Estimate(math.nan, math.nan, 0, "no runs")
    se = float(np.std(per_bed, ddof=1) / math.sqrt(n)) if n > 1 else math.nan
    return Estimate(float(per_bed.mean()), se, n, describe_sampling(values))


def per_bed(values, what):
    """The Estimate of one number computed on each bed (a list of floats, NaN left out)."""
    values = np.array([v for v in values if not math.isnan(v)], dtype=float)
    n = len(values)
    if n == 0:
        return Estimate(math.nan, math.nan, 0, what)
    se = float(np.std(values, ddof=1) / math.sqrt(n)) if n > 1 else math.nan
    return Estimate(float(values.mean()), se, n, what)


def ratio(a, b):
    """a / b with first-order propagation of both standard errors; n: the fewer beds."""
    if not (a.value and b.value) or math.isnan(a.value) or math.isnan(b.value):
        return Estimate(math.nan, math.nan, 0, "")
    r = a.value / b.value
    se = abs(r) * math.hypot(a.se / a.value, b.se / b.value)
    return Estimate(r, se, min(a.n, b.n), a.what if a.what == b.what else f"{a.what}; {b.what}")


def difference(a, b):
    """a − b, standard errors added in quadrature; n: the fewer beds."""
    return Estimate(a.value - b.value, math.hypot(a.se, b.se), min(a.n, b.n),
                    a.what if a.what == b.what else f"{a.what}; {b.what}")


@dataclasses.dataclass
class Clause:
    """One clause of a paper's result: what the paper says, the tolerance in words, what we
    measured (text), and the state with the reason it was given."""
    paper: str
    tolerance: str
    measured: str
    state: str
    why: str = ""

    def line(self):
        why = f" — {self.why}" if self.why else ""
        return f"{self.paper} [{self.tolerance}]: {self.measured} → **{self.state}**{why}"


def pending(paper, tolerance, why):
    return Clause(paper, tolerance, "—", PENDING, why)


def in_band(paper, tolerance, estimate, low, high, measured):
    """A value clause: the paper's value with its tolerance band [low, high]."""
    v, h, n = estimate.value, estimate.half, estimate.n
    if n == 0 or math.isnan(v):
        return pending(paper, tolerance, "no data")
    few = f"; only {n} bed{'s' if n != 1 else ''}: fewer than {MIN_BEDS}" if n < MIN_BEDS else ""
    if low <= v <= high:
        return Clause(paper, tolerance, measured, HOLDS, "the value lies in the band" + few)
    distance = low - v if v < low else v - high
    if n < MIN_BEDS:
        if not math.isnan(h) and distance <= h:
            return Clause(paper, tolerance, measured, PENDING,
                          f"outside the band, only its interval from {n} bed{'s' if n != 1 else ''} reaches it: "
                          f"fewer than {MIN_BEDS} beds decide nothing on an error bar")
        return Clause(paper, tolerance, measured, FAILS, "outside the band" + few)
    if h > high - low:  # an interval wider than the band itself resolves nothing
        return Clause(paper, tolerance, measured, PENDING, "outside the band, with a 95 % interval wider than the band")
    if distance <= h:
        return Clause(paper, tolerance, measured, HOLDS, "its 95 % interval reaches the band")
    return Clause(paper, tolerance, measured, FAILS,
                  f"{distance / estimate.se:.1f} standard errors outside the band" if estimate.se > 0 else "outside the band")


def positive(paper, tolerance, estimate, measured):
    """A direction clause: the paper says `estimate` (a difference, or a slope) is > 0."""
    v, h, n = estimate.value, estimate.half, estimate.n
    if n == 0 or math.isnan(v):
        return pending(paper, tolerance, "no data")
    if v <= 0:
        return Clause(paper, tolerance, measured, FAILS, "the mean is on the other side")
    if not math.isnan(h) and v - h > 0:
        few = f" (only {n} beds: t = {estimate.t:.1f})" if n < MIN_BEDS else ""
        return Clause(paper, tolerance, measured, HOLDS, "the whole 95 % interval is on the paper's side" + few)
    return Clause(paper, tolerance, measured, PENDING,
                  "the 95 % interval includes zero" if n >= 2 else "one bed: no interval")


def verdict(clauses):
    """The result's verdict from its clauses (the module's rule)."""
    states = [c.state for c in clauses]
    if not states:
        return "pending"
    if all(s == HOLDS for s in states):
        return "reproduced"
    if FAILS in states:
        return "partly" if HOLDS in states else "not"
    return "pending"


def summary(clauses):
    """"2 of 4 hold, 1 fails, 1 pending": the table's clause column."""
    count = {s: sum(c.state == s for c in clauses) for s in (HOLDS, FAILS, PENDING)}
    parts = [f"{count[HOLDS]} of {len(clauses)} hold"]
    if count[FAILS]:
        parts.append(f"{count[FAILS]} fail{'s' if count[FAILS] == 1 else ''}")
    if count[PENDING]:
        parts.append(f"{count[PENDING]} pending")
    return ", ".join(parts)


def worst_of(paper, tolerance, clauses):
    """One clause standing for several checks (e.g. one per drop height): fails if any fails,
    else pending if any is pending, else holds; the measured texts joined."""
    states = [c.state for c in clauses]
    state = FAILS if FAILS in states else PENDING if (PENDING in states or not states) else HOLDS
    why = "; ".join(f"{c.measured}: {c.why}" for c in clauses if c.state == state and c.state != HOLDS)
    return Clause(paper, tolerance, "; ".join(c.measured for c in clauses) or "—", state, why)


def bed_means(runs, point, column):
    """{seed: Series of `column` per point (its impact points averaged)} over the beds."""
    keys = point if isinstance(point, list) else [point]
    return {seed: bed.groupby(keys)[column].mean().dropna() for seed, bed in runs.groupby("seed")}


def per_bed_power_law(runs, point, x, y, min_points=3):
    """(exponent, prefactor) Estimates of y = A x^b fitted to each bed on its own (least squares
    in log-log over the bed's points, its impact points averaged first)."""
    keys = point if isinstance(point, list) else [point]
    exponents, prefactors = [], []
    for _, bed in runs.groupby("seed"):
        values = [c for c in dict.fromkeys([x, y]) if c not in keys]  # a key column is kept by reset_index
        pts = bed.groupby(keys)[values].mean().reset_index().dropna(subset=[x, y])
        pts = pts[(pts[x] > 0) & (pts[y] > 0)]
        if len(pts) >= min_points and pts[x].nunique() > 1:
            b, log_a = np.polyfit(np.log(pts[x]), np.log(pts[y]), 1)
            exponents.append(float(b))
            prefactors.append(float(np.exp(log_a)))
    what = f"{len(exponents)} beds, one fit each"
    return per_bed(exponents, what), per_bed(prefactors, what)
