"""From per-seed runs to the numbers of the report: summaries over seeds, rank-sum p-values of
the first two algorithms (FPA against PSO by default) and the paper's own values beside them."""

from __future__ import annotations

from quadtune.evaluation import METRIC_FIELDS
from quadtune.reference import paper_values
from quadtune.stats import ranksum_pvalue, summarize


def wind_key(wind: bool) -> str:
    return "wind" if wind else "no_wind"


def metric_values(runs: list[dict], algorithm: str, scenario: str, wind: bool, metric: str) -> list[float | None]:
    """One value per seed (in seed order) of ``metric`` for that algorithm × scenario × wind."""
    out = []
    for run in runs:
        if run["algorithm"] != algorithm:
            continue
        for row in run["evaluations_rows"]:
            if row["scenario"] == scenario and row["wind"] == wind:
                out.append(row[metric])
    return out


def best_seed(runs: list[dict], algorithm: str) -> int:
    """The seed whose tuning reached the lowest J (eq. 6): its gains draw the report's figures."""
    mine = [r for r in runs if r["algorithm"] == algorithm]
    return min(mine, key=lambda r: (r["cost"], r["seed"]))["seed"]


def aggregate(runs: list[dict], algorithms: list[str], scenarios: list[str]) -> dict:
    """Everything the tables need, JSON-able:

    ``cost[alg]`` summary of the tuned J over seeds (with ``values``), ``cost_pvalue``;
    ``metrics[alg][scenario][wind|no_wind][metric]`` summary with ``values`` and ``diverged`` count;
    ``pvalues[scenario][wind|no_wind][metric]`` rank-sum p-value of algorithms[0] vs algorithms[1];
    ``paper[alg][scenario]`` the paper's numbers; ``best_seed[alg]``; ``convergence[alg]`` per-seed
    best-cost curves."""
    pair = algorithms[:2] if len(algorithms) >= 2 else None
    out: dict = {"algorithms": list(algorithms), "compared": pair, "cost": {}, "metrics": {}, "pvalues": {},
                 "paper": {}, "best_seed": {}, "convergence": {}, "mean_convergence": {}}
    for alg in algorithms:
        mine = [r for r in runs if r["algorithm"] == alg]
        costs = [r["cost"] for r in mine]
        out["cost"][alg] = {**summarize(costs), "values": costs, "seeds": [r["seed"] for r in mine]}
        out["best_seed"][alg] = best_seed(runs, alg)
        out["convergence"][alg] = [r["best_history"] for r in mine]
        out["mean_convergence"][alg] = [r["mean_history"] for r in mine]
        out["paper"][alg] = {s: paper_values(alg, s) for s in scenarios}
        per_scen: dict = {}
        for scen in scenarios:
            per_scen[scen] = {}
            for wind in (False, True):
                cell = {}
                for m in METRIC_FIELDS:
                    vals = metric_values(runs, alg, scen, wind, m)
                    cell[m] = {**summarize(vals), "values": vals}
                flights = [row for r in mine for row in r["evaluations_rows"]
                           if row["scenario"] == scen and row["wind"] == wind]
                cell["diverged"] = sum(bool(row["diverged"]) for row in flights)
                per_scen[scen][wind_key(wind)] = cell
        out["metrics"][alg] = per_scen
    if pair:
        a, b = pair
        out["cost_pvalue"] = ranksum_pvalue(out["cost"][a]["values"], out["cost"][b]["values"])
        for scen in scenarios:
            out["pvalues"][scen] = {}
            for wind in (False, True):
                out["pvalues"][scen][wind_key(wind)] = {
                    m: ranksum_pvalue(metric_values(runs, a, scen, wind, m), metric_values(runs, b, scen, wind, m))
                    for m in METRIC_FIELDS
                }
    else:
        out["cost_pvalue"] = None
    return out
