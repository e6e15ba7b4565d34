"""The report's tables as (title, header, rows) data, rendered to Markdown or HTML.

Building the cells once and rendering twice keeps report.md and report.html identical in content.
"""

from __future__ import annotations

import html
import math
from dataclasses import dataclass

import numpy as np

from quadtune.control import AXES, TERMS
from quadtune.paper.aggregate import wind_key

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


def _summary_cells(s: dict, n_total: int, paper: float | None, with_paper: bool) -> list[str]:
    mean = "—" if s["mean"] is None else f"{fmt(s['mean'])} ± {fmt(s['std'], 3)}"
    if 0 < s["n"] < n_total or s["n"] == 0:
        mean += f" (n={s['n']}/{n_total})"
    cells = [mean, fmt(s["best"]), fmt(s["median"])]
    if with_paper:
        cells.append(fmt(paper))
    return cells


def _alg_header(algorithms: list[str], with_paper: bool, pair: list[str] | None) -> list[str]:
    cols = []
    for a in algorithms:
        A = a.upper()
        cols += [f"{A} mean ± std", f"{A} best", f"{A} median"] + ([f"{A} paper"] if with_paper else [])
    if pair:
        cols.append(f"p ({pair[0].upper()} vs {pair[1].upper()})")
    return cols


def _metric_row(agg: dict, n_seeds: int, scenario: str, wind: bool, metric: str, lead: list[str]) -> list[str]:
    """One table row: ``lead`` cells, each algorithm's summary (with the paper's value when there
    is no wind) and the rank-sum p-value cell of the compared pair."""
    algs, pair = agg["algorithms"], agg["compared"]
    cell = agg["metrics"]
    row = list(lead)
    for a in algs:
        s = cell[a][scenario][wind_key(wind)][metric]
        row += _summary_cells(s, n_seeds, agg["paper"][a].get(scenario, {}).get(metric), not wind)
    if pair:
        sa, sb = (cell[a][scenario][wind_key(wind)][metric] for a in pair)
        row.append(p_cell(agg["pvalues"][scenario][wind_key(wind)][metric], sa, sb, pair))
    return row


def table3(agg: dict, n_seeds: int, wind: bool, scenario: str = "step") -> Table:
    """Analogue of Table 3: per axis settling time (2 %) and overshoot of the step response."""
    algs, pair = agg["algorithms"], agg["compared"]
    with_paper = not wind
    rows = [
        _metric_row(agg, n_seeds, scenario, wind, f"{q}_{axis}", [axis, METRIC_LABELS[q]])
        for axis in ("x", "y", "z")
        for q in ("settling_time_s", "overshoot_pct")
    ]
    title = f"Table 3 analogue: step response{' under wind' if wind else ''} (over {n_seeds} seeds)"
    note = ("Settling time from t = 0 into a ±2 % band of the step, overshoot in % of the step (DESIGN.md). "
            "n=k/N: only k of N seeds settled within the flight. Best = minimum over seeds.")
    return Table(title, ["axis", "quantity"] + _alg_header(algs, with_paper, pair), rows, note)


def table4(agg: dict, n_seeds: int, scenarios: list[str], wind: bool) -> Table:
    """Analogue of Table 4: RMSE, MAE, IAE, ITAE of the 3-D Euclidean error on each trajectory."""
    algs, pair = agg["algorithms"], agg["compared"]
    with_paper = not wind
    rows = [
        _metric_row(agg, n_seeds, scen, wind, m, [scen, METRIC_LABELS[m]])
        for scen in scenarios
        for m in TRACKING_METRICS
    ]
    title = f"Table 4 analogue: tracking metrics{' under wind' if wind else ''} (over {n_seeds} seeds)"
    note = "" if not wind else "The paper reports no table under wind (Figures 6–9 only)."
    return Table(title, ["scenario", "metric"] + _alg_header(algs, with_paper, pair), rows, note)


def cost_table(agg: dict) -> Table:
    """The tuned objective J (eq. 6) over seeds."""
    rows = []
    for a in agg["algorithms"]:
        s = agg["cost"][a]
        rows.append([a.upper(), str(s["n"]), f"{fmt(s['mean'])} ± {fmt(s['std'], 3)}", fmt(s["best"]), fmt(s["median"]),
                     fmt(s["worst"]), str(agg["best_seed"][a])])
    note = ""
    if agg["compared"]:
        a, b = agg["compared"]
        p = p_cell(agg["cost_pvalue"], agg["cost"][a], agg["cost"][b], [a, b])
        note = (f"Two-sided rank-sum p-value of J, {a.upper()} vs {b.upper()}: {p}. "
                "Where p < 0.05 the cell names the algorithm with the lower median.")
    return Table("Tuned objective J (eq. 6, step, α per metre of overshoot)",
                 ["algorithm", "seeds", "mean ± std", "best", "median", "worst", "best seed"], rows, note)


def convergence_table(agg: dict) -> Table:
    """Median best J at a few checkpoints of the run."""
    rows = []
    header = ["algorithm"]
    checkpoints: list[int] = []
    for a in agg["algorithms"]:
        curves = agg["convergence"][a]
        n = len(curves[0])
        if not checkpoints:
            checkpoints = sorted({1, max(1, n // 10), max(1, n // 4), max(1, n // 2), n})
            header += [f"it {c}" for c in checkpoints]
        med = np.median(np.asarray(curves, float), axis=0)
        rows.append([a.upper()] + [fmt(float(med[c - 1])) for c in checkpoints])
    return Table("Convergence: median over seeds of the best J so far", header, rows)


def gains_table(runs: list[dict], agg: dict) -> Table:
    """The best seed's gains of each algorithm, [kp, ki, kd] per axis."""
    header = ["axis"] + [f"{a.upper()} {t}" for a in agg["algorithms"] for t in TERMS]
    by_alg = {a: next(r for r in runs if r["algorithm"] == a and r["seed"] == agg["best_seed"][a])
              for a in agg["algorithms"]}
    rows = []
    for i, axis in enumerate(AXES):
        row = [axis]
        for a in agg["algorithms"]:
            row += [f"{by_alg[a]['gains'][3 * i + j]:.4f}" for j in range(3)]
        rows.append(row)
    return Table("Gains of each algorithm's best seed", header, rows)
