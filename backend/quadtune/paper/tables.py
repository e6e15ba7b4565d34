"""The report's tables as (title, header, rows) data, rendered to Markdown or HTML.

Building the cells once and rendering twice keeps report.md and report.html identical in content.
"""

from __future__ import annotations

import html
import math
from dataclasses import dataclass

import numpy as np

from quadtune.comparison import cost_pvalue, group, pvalue
from quadtune.control import AXES, TERMS

TRACKING_METRICS = ("rmse", "mae", "iae", "itae")
METRIC_LABELS = {"rmse": "RMSE [m]", "mae": "MAE [m]", "iae": "IAE [m s]", "itae": "ITAE [m s²]",
                 "settling_time_s": "settling time (2 %) [s]", "overshoot_pct": "overshoot [%]"}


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


def p_cell(p: float | None, a_stats: dict, b_stats: dict, pair: list[str]) -> str:
    """The p-value, and below 0.05 which algorithm has the lower median (every metric: lower is better)."""
    text = fmt_p(p)
    if p is not None and p < 0.05 and a_stats["median"] is not None and b_stats["median"] is not None:
        lower = pair[0] if a_stats["median"] < b_stats["median"] else pair[1]
        text += f" ({lower.upper()} lower)"
    return text


def _summary_cells(s: dict | None, n_total: int, paper: float | None, with_paper: bool) -> list[str]:
    if s is None:  # no flight of this tuner on this scenario
        s = {"n": 0, "mean": None, "std": None, "best": None, "median": None}
    mean = "—" if s["mean"] is None else f"{fmt(s['mean'])} ± {fmt(s['std'], 3)}"
    if 0 < s["n"] < n_total or s["n"] == 0:
        mean += f" (n={s['n']}/{n_total})"
    cells = [mean, fmt(s["best"]), fmt(s["median"])]
    if with_paper:
        cells.append(fmt(paper))
    return cells


def _alg_header(tuners: list[str], with_paper: bool, pair: list[str] | None) -> list[str]:
    cols = []
    for a in tuners:
        A = a.upper()
        cols += [f"{A} mean ± std", f"{A} best", f"{A} median"] + ([f"{A} paper"] if with_paper else [])
    if pair:
        cols.append(f"p ({pair[0].upper()} vs {pair[1].upper()})")
    return cols


@dataclass(frozen=True)
class View:
    """What the tables render: one comparison (``quadtune.comparison.compare``), the tuners in report
    order, the pair whose rank-sum p-value gets a column, and the number of seeds per tuner."""

    cmp: dict
    tuners: list[str]
    pair: list[str] | None
    n_seeds: int

    @classmethod
    def of(cls, cmp: dict, tuners: list[str], n_seeds: int) -> View:
        return cls(cmp, list(tuners), list(tuners[:2]) if len(tuners) >= 2 else None, n_seeds)

    def summary(self, tuner: str, scenario: str, wind: bool, metric: str) -> dict | None:
        g = group(self.cmp, tuner, scenario, wind)
        return None if g is None else g["metrics"][metric]

    def paper(self, tuner: str, scenario: str, metric: str) -> float | None:
        g = group(self.cmp, tuner, scenario, False)
        return None if g is None else g["paper"].get(metric)


def _metric_row(v: View, scenario: str, wind: bool, metric: str, lead: list[str]) -> list[str]:
    """One table row: ``lead`` cells, each tuner's summary (with the paper's value when there is no
    wind) and the rank-sum p-value cell of the compared pair."""
    row = list(lead)
    for a in v.tuners:
        row += _summary_cells(v.summary(a, scenario, wind, metric), v.n_seeds, v.paper(a, scenario, metric), not wind)
    if v.pair:
        sa, sb = (v.summary(a, scenario, wind, metric) for a in v.pair)
        p = pvalue(v.cmp, scenario, wind, metric, *v.pair)
        row.append(p_cell(p, sa, sb, v.pair) if sa is not None and sb is not None else fmt_p(p))
    return row


def table3(v: View, wind: bool, scenario: str = "step") -> Table:
    """Analogue of Table 3: per axis settling time (2 %) and overshoot of the step response."""
    rows = [
        _metric_row(v, scenario, wind, f"{q}_{axis}", [axis, METRIC_LABELS[q]])
        for axis in ("x", "y", "z")
        for q in ("settling_time_s", "overshoot_pct")
    ]
    title = f"Table 3 analogue: step response{' under wind' if wind else ''} (over {v.n_seeds} seeds)"
    note = ("Settling time from t = 0 into a ±2 % band of the step, overshoot in % of the step (docs/engine.md). "
            "n=k/N: only k of N seeds settled within the flight. Best = minimum over seeds.")
    return Table(title, ["axis", "quantity"] + _alg_header(v.tuners, not wind, v.pair), rows, note)


def table4(v: View, scenarios: list[str], wind: bool) -> Table:
    """Analogue of Table 4: RMSE, MAE, IAE, ITAE of the 3-D Euclidean error on each trajectory."""
    rows = [
        _metric_row(v, scen, wind, m, [scen, METRIC_LABELS[m]])
        for scen in scenarios
        for m in TRACKING_METRICS
    ]
    title = f"Table 4 analogue: tracking metrics{' under wind' if wind else ''} (over {v.n_seeds} seeds)"
    note = "" if not wind else "The paper reports no table under wind (Figures 6–9 only)."
    return Table(title, ["scenario", "metric"] + _alg_header(v.tuners, not wind, v.pair), rows, note)


def cost_table(v: View) -> Table:
    """The tuned objective J (eq. 6) over seeds."""
    rows = []
    for a in v.tuners:
        s = v.cmp["cost"][a]
        rows.append([a.upper(), str(s["n"]), f"{fmt(s['mean'])} ± {fmt(s['std'], 3)}", fmt(s["best"]), fmt(s["median"]),
                     fmt(s["worst"]), str(s["best_job"]["seed"])])
    note = ""
    if v.pair:
        a, b = v.pair
        p = p_cell(cost_pvalue(v.cmp, a, b), v.cmp["cost"][a], v.cmp["cost"][b], [a, b])
        note = (f"Two-sided rank-sum p-value of J, {a.upper()} vs {b.upper()}: {p}. "
                "Where p < 0.05 the cell names the algorithm with the lower median.")
    return Table("Tuned objective J (eq. 6, step, α per metre of overshoot)",
                 ["algorithm", "seeds", "mean ± std", "best", "median", "worst", "best seed"], rows, note)


def convergence_table(v: View) -> Table:
    """Median best J at a few checkpoints of the run."""
    rows = []
    header = ["algorithm"]
    checkpoints: list[int] = []
    for a in v.tuners:
        curves = [c["best_cost"] for c in v.cmp["convergence"][a]]
        n = len(curves[0])
        if not checkpoints:
            checkpoints = sorted({1, max(1, n // 10), max(1, n // 4), max(1, n // 2), n})
            header += [f"it {c}" for c in checkpoints]
        med = np.median(np.asarray(curves, float), axis=0)
        rows.append([a.upper()] + [fmt(float(med[c - 1])) for c in checkpoints])
    return Table("Convergence: median over seeds of the best J so far", header, rows)


def gains_table(v: View) -> Table:
    """The best seed's gains of each algorithm, [kp, ki, kd] per axis."""
    header = ["axis"] + [f"{a.upper()} {t}" for a in v.tuners for t in TERMS]
    rows = []
    for i, axis in enumerate(AXES):
        row = [axis]
        for a in v.tuners:
            gains = v.cmp["cost"][a]["best_job"]["gains"]
            row += [f"{gains[3 * i + j]:.4f}" for j in range(3)]
        rows.append(row)
    return Table("Gains of each algorithm's best seed", header, rows)
