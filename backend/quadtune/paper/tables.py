"""The report's tables as (title, header, rows) data, rendered to Markdown or HTML.

Building the cells once and rendering twice keeps report.md and report.html identical in content.

Two readings of the paper's Table 4 (docs/paper.md): **reading A**, the paper's text (eq. 6 is
integrated "over the duration of the tested trajectory"), flies each trajectory with gains tuned on
that trajectory; **reading B**, "one controller for all scenarios", flies the step-tuned gains
everywhere. Algorithms are compared only within one tuning set-up.
"""

from __future__ import annotations

import html
import math
from collections.abc import Iterator
from dataclasses import dataclass
from itertools import combinations

import numpy as np

from quadtune.comparison import cost_pair_stats, group, pair_stats, tuner_for
from quadtune.control import GAIN_NAMES
from quadtune.reference import paper_values
from quadtune.stats import min_ranksum_pvalue

TRACKING_METRICS = ("rmse", "mae", "iae", "itae")
METRIC_LABELS = {"rmse": "RMSE [m]", "mae": "MAE [m]", "iae": "IAE [m s]", "itae": "ITAE [m s²]",
                 "settling_time_s": "settling time (2 %) [s]", "settling_time_5pct_s": "settling time (5 %) [s]",
                 "overshoot_pct": "overshoot [%]"}


@dataclass
class Table:
    title: str
    header: list[str]
    rows: list[list[str]]
    note: str = ""

    def markdown(self) -> str:
        lines = [f"### {self.title}", "", "| " + " | ".join(self.header) + " |",
                 "|" + "|".join("---" for _ in self.header) + "|"]
        lines += ["| " + " | ".join(r) + " |" for r in self.rows]
        if self.note:
            lines += ["", self.note]
        return "\n".join(lines) + "\n"

    def html(self) -> str:
        head = "".join(f"<th>{html.escape(h)}</th>" for h in self.header)
        body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in self.rows)
        note = f"<p class='note'>{html.escape(self.note)}</p>" if self.note else ""
        table = f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"
        return f"<h3>{html.escape(self.title)}</h3>{table}{note}"


def fmt(v: float | None, digits: int = 5) -> str:
    """Five significant digits; scientific notation for the very large (divergence penalties) and small."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    if v != 0 and (abs(v) >= 1e5 or abs(v) < 1e-3):
        return f"{v:.3e}"
    return f"{v:.{digits}g}"


def fmt_p(p: float | None) -> str:
    if p is None:
        return "—"
    return f"{p:.2e}" if p < 1e-3 else f"{p:.3f}"


def fmt_ratio(ours: float | None, paper: float | None) -> str:
    """Our value over the paper's, e.g. "1.02×" (— where either is missing)."""
    if ours is None or paper is None or paper == 0:
        return "—"
    return f"{ours / paper:.2f}×"


def stats_cell(st: dict | None, pair: tuple[str, str]) -> str:
    """p-value and Vargha–Delaney A = P(first lower) of one pair; below 0.05 also who is lower."""
    if st is None or st["p"] is None and st["a_lower"] is None:
        return "—"
    text = fmt_p(st["p"])
    md = st["median_diff"]["diff"]
    if st["p"] is not None and st["p"] < 0.05 and md is not None and md != 0:
        text += f" ({(pair[0] if md < 0 else pair[1]).upper()} lower)"
    if st["a_lower"] is not None:
        text += f", A={st['a_lower']:.2f}"
    return text


def stats_note(n_seeds: int) -> str:
    """What the p-value and A columns can say with ``n_seeds`` per side (docs/paper.md "Statistics")."""
    floor = min_ranksum_pvalue(n_seeds)
    text = (f"p: two-sided exact rank-sum test; A = P(first algorithm's value is lower), 0.5 = no effect "
            f"(Vargha–Delaney; |A − 0.5| ≥ 0.21 is large). With {n_seeds} seeds a side the smallest possible "
            f"p is 2/C({2 * n_seeds}, {n_seeds}) = {fmt_p(floor)}")
    if floor >= 0.05:
        return text + ": no cell of this table can reach 0.05, whatever the difference — read A instead."
    return text + "."


def _summary_cells(s: dict | None, n_total: int, paper: float | None, with_paper: bool) -> list[str]:
    if s is None:  # no flight of this tuner on this scenario
        s = {"n": 0, "mean": None, "std": None, "best": None, "median": None}
    mean = "—" if s["mean"] is None else f"{fmt(s['mean'])} ± {fmt(s['std'], 3)}"
    if s["n"] < n_total:  # some seeds never settled (or diverged): the cell averages only k of n
        mean += f" (n={s['n']}/{n_total})"
    cells = [mean, fmt(s["best"]), fmt(s["median"])]
    if with_paper:
        cells += [fmt(paper), fmt_ratio(s["median"], paper)]
    return cells


@dataclass(frozen=True)
class View:
    """What the tables render: one comparison (``quadtune.comparison.compare``), the algorithms in
    report order and the number of seeds per tuner. Tuners are looked up by (algorithm, tuning set-up)."""

    cmp: dict
    algorithms: list[str]
    n_seeds: int

    @classmethod
    def of(cls, cmp: dict, algorithms: list[str], n_seeds: int) -> View:
        return cls(cmp, list(algorithms), n_seeds)

    @property
    def pairs(self) -> list[tuple[str, str]]:
        return list(combinations(self.algorithms, 2))

    @property
    def setups(self) -> list[str]:
        """Tuning set-ups in report order: the step, the trajectories, then robust (under-wind) ones, then
        set-ups whose label names a further difference (the stability-aware twins, "step · require_stable
        true") in the same order."""
        return sorted(self.cmp.get("tuning_setups", []),
                      key=lambda s: (" · " in s, s.split(" · ")[0] != "step", "+wind" in s, s))

    def tuner(self, algorithm: str, setup: str) -> str | None:
        return tuner_for(self.cmp, algorithm, setup)

    def tuners(self) -> Iterator[tuple[str, str, str]]:
        """(set-up, algorithm, tuner) of every tuner there is, in report order: set-ups, then
        algorithms."""
        for setup in self.setups:
            for algorithm in self.algorithms:
                t = self.tuner(algorithm, setup)
                if t is not None:
                    yield setup, algorithm, t

    def summary(self, algorithm: str, setup: str, scenario: str, wind: bool, metric: str) -> dict | None:
        t = self.tuner(algorithm, setup)
        g = None if t is None else group(self.cmp, t, scenario, wind)
        return None if g is None else g["metrics"][metric]

    def pair(self, pair: tuple[str, str], setup: str, scenario: str, wind: bool, metric: str) -> dict | None:
        ta, tb = (self.tuner(a, setup) for a in pair)
        return None if ta is None or tb is None else pair_stats(self.cmp, scenario, wind, metric, ta, tb)


def _alg_header(algorithms: list[str], with_paper: bool, pairs: list[tuple[str, str]]) -> list[str]:
    cols = []
    for a in algorithms:
        A = a.upper()
        cols += [f"{A} mean ± std", f"{A} best", f"{A} median"] + ([f"{A} paper", f"{A} ratio"] if with_paper else [])
    cols += [f"p, A ({a.upper()} vs {b.upper()})" for a, b in pairs]
    return cols


def _metric_row(v: View, setup: str, scenario: str, wind: bool, metric: str, lead: list[str]) -> list[str]:
    """One table row: ``lead`` cells, each algorithm's summary of the gains tuned on ``setup`` (with
    the paper's value and our median's ratio to it when there is no wind), then each pair's p and A."""
    row = list(lead)
    for a in v.algorithms:
        paper = paper_values(a, scenario).get(metric)
        row += _summary_cells(v.summary(a, setup, scenario, wind, metric), v.n_seeds, paper, not wind)
    row += [stats_cell(v.pair(pair, setup, scenario, wind, metric), pair) for pair in v.pairs]
    return row


def table3(v: View, wind: bool, scenario: str = "step", setup: str = "step") -> Table:
    """Analogue of Table 3: per axis settling time (2 %) and overshoot of the step response of the
    gains tuned on ``setup``."""
    rows = [
        _metric_row(v, setup, scenario, wind, f"{q}_{axis}", [axis, METRIC_LABELS[q]])
        for axis in ("x", "y", "z")
        for q in ("settling_time_s", "overshoot_pct")
    ]
    title = (f"Table 3 analogue: step response{' under wind' if wind else ''}, gains tuned on {setup} "
             f"(over {v.n_seeds} seeds)")
    note = ("Settling time from t = 0 into a ±2 % band of the step, overshoot in % of the step (docs/engine.md). "
            "n=k/N: only k of N seeds settled within the flight, and the cell averages those k. Best = minimum "
            "over seeds; ratio = our median / the paper's number. " + stats_note(v.n_seeds))
    if wind:
        note += (" Under one wind and this textbook rule a disturbed step rarely settles: the robust table "
                 "(with a robust row) flies these gains under several unseen winds and counts a step as settled "
                 "only with the end of the flight held inside the band, with the band each flight does hold.")
    return Table(title, ["axis", "quantity"] + _alg_header(v.algorithms, not wind, v.pairs), rows, note)


READINGS = {
    "own": ("reading A — each trajectory flown with gains tuned on it (eq. 6 over the tested trajectory: "
            "the paper's text)"),
    "step": "reading B — one controller for all scenarios: the step-tuned gains flown on every trajectory",
}


def reading_setup(reading: str, scenario: str) -> str:
    """The tuning set-up whose gains a reading flies on ``scenario``."""
    return scenario if reading == "own" else "step"


def table4(v: View, scenarios: list[str], wind: bool, reading: str = "own") -> Table:
    """Analogue of Table 4: RMSE, MAE, IAE, ITAE of the 3-D Euclidean error on each trajectory, in
    one of the two readings (``READINGS``)."""
    rows = [
        _metric_row(v, reading_setup(reading, scen), scen, wind, m, [scen, METRIC_LABELS[m]])
        for scen in scenarios
        for m in TRACKING_METRICS
    ]
    title = f"Table 4 analogue{' under wind' if wind else ''}, {READINGS[reading]} (over {v.n_seeds} seeds)"
    note = "ratio = our median / the paper's number. " + stats_note(v.n_seeds)
    if wind:
        note = "The paper reports no table under wind (Figures 6–9 only). " + stats_note(v.n_seeds)
    return Table(title, ["scenario", "metric"] + _alg_header(v.algorithms, not wind, v.pairs), rows, note)


def readings_table(v: View, scenarios: list[str]) -> Table:
    """Which reading of Table 4 comes closer to the paper: our median in each reading, as a ratio to
    the paper's number, per trajectory × algorithm × metric (no wind)."""
    rows = []
    for scen in scenarios:
        for a in v.algorithms:
            paper = paper_values(a, scen)
            if not paper:
                continue
            for m in TRACKING_METRICS:
                own = v.summary(a, reading_setup("own", scen), scen, False, m)
                step = v.summary(a, "step", scen, False, m)
                mo, ms = (None if s is None else s["median"] for s in (own, step))
                rows.append([scen, a.upper(), METRIC_LABELS[m], fmt(paper[m]), fmt(mo), fmt_ratio(mo, paper[m]),
                             fmt(ms), fmt_ratio(ms, paper[m])])
    note = ("Reading A (tuned on the trajectory itself) is what the paper's text describes for eq. 6; reading B "
            "keeps one step-tuned controller for every scenario. Ratio = our median over seeds / the paper's "
            "single run; 1.00× is the paper's number.")
    return Table("Table 4 readings against the paper (no wind, medians over seeds)",
                 ["scenario", "algorithm", "metric", "paper", "A: tuned on it", "A ratio", "B: step-tuned", "B ratio"],
                 rows, note)


def cost_table(v: View) -> Table:
    """The tuned objective J (eq. 6) over seeds, per tuning set-up (J of different set-ups are
    different objectives: compare within a set-up only)."""
    rows = []
    for setup, a, t in v.tuners():
        s = v.cmp["cost"][t]
        rows.append([setup, a.upper(), str(s["n"]), f"{fmt(s['mean'])} ± {fmt(s['std'], 3)}", fmt(s["best"]),
                     fmt(s["median"]), fmt(s["worst"]), str(s["best_job"]["seed"])])
    return Table("Tuned objective J (eq. 6 on the tuning set-up, α per metre of overshoot)",
                 ["tuned on", "algorithm", "seeds", "mean ± std", "best", "median", "worst", "best seed"], rows,
                 "J is the objective each run minimised, so it compares algorithms within one set-up only.")


def effect_table(v: View) -> Table:
    """Per tuning set-up and pair of algorithms: the J rank-sum p-value, A and the median difference
    with the Hodges–Lehmann shift's interval."""
    rows = []
    for setup in v.setups:
        for a, b in v.pairs:
            ta, tb = v.tuner(a, setup), v.tuner(b, setup)
            st = None if ta is None or tb is None else cost_pair_stats(v.cmp, ta, tb)
            if st is None:
                continue
            md = st["median_diff"]
            ci = "—" if md["diff"] is None else (f"{fmt(md['diff'])}; HL {fmt(md['hl'])} [{fmt(md['low'])}, "
                                                  f"{fmt(md['high'])}] at {100 * md['confidence']:.1f} %")
            a12 = "—" if st["a_lower"] is None else f"{st['a_lower']:.2f} ({st['magnitude']})"
            rows.append([setup, f"{a.upper()} vs {b.upper()}", fmt_p(st["p"]), fmt_p(st["min_p"]), a12, ci])
    note = ("Median difference first − second; HL: the Hodges–Lehmann shift (the median of all pairwise "
            "differences) with its distribution-free interval, which inverts the rank-sum test: 95 %, or the "
            "level the seeds allow (the whole range of differences, 1 − 2/C(2n, n)). " + stats_note(v.n_seeds))
    return Table("Tuned J: algorithms compared within each tuning set-up",
                 ["tuned on", "pair", "p", "smallest possible p", "A", "median difference; HL [interval]"], rows, note)


def kruskal_table(v: View) -> Table | None:
    """Three or more algorithms on one problem: Kruskal–Wallis on the tuned J and Dunn's pairs with
    Holm's correction (the comparison's ``kruskal`` entries whose metric is the cost)."""
    rows = []
    for e in v.cmp.get("kruskal", []):
        if e["metric"] != "cost":
            continue
        dunn = "; ".join(f"{d['a']} vs {d['b']}: z = {d['z']:.2f}, p_Holm = {fmt_p(d['p_holm'])}" for d in e["dunn"])
        rows.append([e["problem"], str(e["budget"]), f"{e['h']:.3f}", fmt_p(e["p"]), dunn])
    if not rows:
        return None
    return Table("Tuned J, three or more algorithms on one problem: Kruskal–Wallis and Dunn (Holm)",
                 ["tuned on", "evaluations", "H", "p", "Dunn pairs"], rows,
                 "Dunn's z on the pooled mid-ranks (tie-corrected), two-sided, Holm-adjusted over the pairs of "
                 "each row. Every metric of every flight has the same test in the comparison's JSON (kruskal).")


def friedman_table(v: View) -> Table | None:
    """Algorithms across problems (the tuning set-ups as blocks): Friedman on the median tuned J,
    mean ranks, Nemenyi's critical difference and the groups a CD diagram joins (Demšar 2006)."""
    rows = []
    for f in v.cmp.get("friedman", []):
        ranks = ", ".join(f"{t} {f['mean_ranks'][t]:.2f}" for t in sorted(f["mean_ranks"], key=f["mean_ranks"].get))
        cliques = "; ".join("{" + ", ".join(c) + "}" for c in f["cliques"]) or "none"
        rows.append([", ".join(f["problems"]), str(f["budget"]), f"{f['chi2']:.3f}", fmt_p(f["p"]), ranks,
                     f"{f['cd']:.3f}", cliques])
    if not rows:
        return None
    return Table("Across problems: Friedman test, mean ranks and critical difference",
                 ["problems (blocks)", "evaluations", "χ²_F", "p", "mean rank (1 = best)", "CD (α = 0.05)",
                  "not significantly different"], rows,
                 "Each block ranks the algorithms by their median tuned J over seeds on that problem. Two "
                 "algorithms whose mean ranks differ by less than CD (Nemenyi) are not told apart; with a few "
                 "problems as blocks the test is weak (Demšar 2006).")


def anytime_table(v: View) -> Table | None:
    """Per tuning set-up and algorithm: the expected running time (evaluations) to the targets
    J_best·(1 + 10⁻ᵏ), k = 1 … 4, with how many seeds reached each, and the fixed-target ECDF's
    final value (the comparison's ``anytime``: COCO's and IOHprofiler's fixed-target view)."""
    rows: list[list[str]] = []
    exponents: list[int] = []
    for a in v.cmp.get("anytime", []):
        exponents = a["target_exponents"]
        for name, s in a["setups"].items():
            cells = [f"{fmt(e)} ({k}/{s['runs']})" if e is not None else f"— (0/{s['runs']})"
                     for e, k in zip(s["ert"], s["successes"], strict=True)]
            final = s["ecdf"]["fraction"][-1] if s["ecdf"]["fraction"] else 0.0
            rows.append([a["problem"], name, fmt(a["j_best"]), *cells, f"{final:.2f}"])
    if not rows:
        return None
    return Table("Anytime performance: expected running time to relative targets",
                 ["tuned on", "set-up", "J_best", *[f"ERT, J ≤ J_best·(1 + 1e-{k})" for k in exponents],
                  "ECDF at the end"], rows,
                 "J_best: the best final J any run found on that problem. ERT (COCO): the evaluations all seeds "
                 "spent (an unsuccessful one its whole budget) over the seeds that reached the target, read at "
                 "the end of each iteration; (k/n) the seeds that reached it. ECDF: the fraction of (seed, "
                 "target) pairs reached within the budget.")


def convergence_table(v: View) -> Table:
    """Median best J at a few checkpoints of the run, per tuning set-up."""
    rows = []
    header = ["tuned on", "algorithm"]
    checkpoints: list[int] = []
    for setup, a, t in v.tuners():
        curves = [c["best_cost"] for c in v.cmp["convergence"][t]]
        n = len(curves[0])
        if not checkpoints:
            checkpoints = sorted({1, max(1, n // 10), max(1, n // 4), max(1, n // 2), n})
            header += [f"it {c}" for c in checkpoints]
        med = np.median(np.asarray(curves, float), axis=0)
        rows.append([setup, a.upper()] + [fmt(float(med[min(c, n) - 1])) for c in checkpoints])
    return Table("Convergence: median over seeds of the best J so far", header, rows)


def gains_table(v: View) -> Table:
    """The best seed's gains of each tuner, one row each (Table 2's order)."""
    rows = []
    for setup, a, t in v.tuners():
        best = v.cmp["cost"][t]["best_job"]
        rows.append([setup, a.upper(), str(best["seed"])] + [f"{g:.4f}" for g in best["gains"]])
    return Table("Gains of each tuner's best seed", ["tuned on", "algorithm", "seed", *GAIN_NAMES], rows)
