"""The one comparison of tuning runs over seeds (docs/api.md "Comparison"): summaries per tuner ×
scenario × wind, rank-sum p-values between tuners, the paper's values, convergence curves.

Pure: it takes ``JobOutcome`` records (what a succeeded job left in the store) and returns JSON-able
data. The service's compare endpoints (``quadtune.store.comparison.compare_jobs`` loads the records)
and the paper report (``quadtune.paper``) both render this one result, so the dashboard and the
report cannot disagree about a number.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass, field
from itertools import combinations

from quadtune.evaluation import METRIC_FIELDS
from quadtune.reference import paper_values
from quadtune.stats import ranksum_pvalue, summarize


@dataclass(frozen=True)
class JobOutcome:
    """One succeeded job: its identity, tuned result, per-flight metric rows and convergence curve."""

    job_id: int
    algorithm: str
    tuning_scenario: str  # the (first) scenario it was tuned on
    seed: int
    cost: float  # final best J (eq. 6)
    gains: tuple[float, ...]
    evaluations: tuple[dict, ...] = ()  # {scenario, wind, wind_seed, diverged, METRIC_FIELDS...}, stored order
    best_history: tuple[float, ...] = ()  # best J after each iteration
    mean_history: tuple[float, ...] = ()
    wall_s: float = 0.0  # tuning time of the job (elapsed_s in the store)
    extra: dict = field(default_factory=dict, compare=False)


def tuner_name(job: JobOutcome, several_tuning_scenarios: bool) -> str:
    """The compared unit: the algorithm, or ``algorithm@scenario`` when jobs were tuned on several."""
    return f"{job.algorithm}@{job.tuning_scenario}" if several_tuning_scenarios else job.algorithm


def _summary(values: list[tuple[int, int, float | None]]) -> dict:
    out = summarize([v for _, _, v in values])
    out["values"] = [{"job_id": j, "seed": sd, "value": v} for j, sd, v in values]
    return out


def compare(outcomes: Sequence[JobOutcome]) -> dict:
    """Every number the compare page and the report tables show, from the jobs' outcomes.

    Values inside a summary are in the order of ``outcomes`` (callers pass them by job id, which is
    seed order inside an experiment)."""
    jobs = list(outcomes)
    several = len({j.tuning_scenario for j in jobs}) > 1
    name = {j.job_id: tuner_name(j, several) for j in jobs}
    tuners = sorted(set(name.values()))
    groups: dict[tuple[str, str, bool], list[tuple[JobOutcome, dict]]] = defaultdict(list)
    for j in jobs:
        for row in j.evaluations:
            groups[(name[j.job_id], row["scenario"], bool(row["wind"]))].append((j, row))

    out_groups = []
    per_metric: dict[tuple[str, bool, str], dict[str, list]] = defaultdict(dict)
    for (t, scen, wind), rows in sorted(groups.items()):
        first = rows[0][0]
        metrics = {}
        for m in METRIC_FIELDS:
            vals = [(j.job_id, j.seed, row.get(m)) for j, row in rows]
            metrics[m] = _summary(vals)
            per_metric[(scen, wind, m)][t] = [v for _, _, v in vals]
        out_groups.append({
            "tuner": t, "algorithm": first.algorithm, "tuning_scenario": first.tuning_scenario, "scenario": scen,
            "wind": wind, "job_ids": [j.job_id for j, _ in rows], "seeds": [j.seed for j, _ in rows],
            "diverged": sum(bool(row["diverged"]) for _, row in rows),
            "metrics": metrics, "paper": {} if wind else paper_values(first.algorithm, scen),
        })
    pvalues = [
        {"scenario": scen, "wind": wind, "metric": m, "a": a, "b": b, "p": ranksum_pvalue(vals[a], vals[b])}
        for (scen, wind, m), vals in sorted(per_metric.items())
        for a, b in combinations(sorted(vals), 2)
    ]
    by_tuner: dict[str, list[JobOutcome]] = defaultdict(list)
    for j in jobs:
        by_tuner[name[j.job_id]].append(j)
    cost = {}
    for t, mine in by_tuner.items():
        best = min(mine, key=lambda j: (j.cost, j.seed))  # its gains draw the report's figures
        cost[t] = {**_summary([(j.job_id, j.seed, j.cost) for j in mine]),
                   "best_job": {"job_id": best.job_id, "seed": best.seed, "gains": list(best.gains)}}
    cost_pvalues = [
        {"a": a, "b": b, "p": ranksum_pvalue([v["value"] for v in cost[a]["values"]],
                                             [v["value"] for v in cost[b]["values"]])}
        for a, b in combinations(sorted(cost), 2)
    ]
    convergence = {
        t: [{"job_id": j.job_id, "seed": j.seed, "best_cost": list(j.best_history),
             "mean_cost": list(j.mean_history)} for j in mine]
        for t, mine in by_tuner.items()
    }
    return {
        "job_ids": [j.job_id for j in jobs],
        "tuners": tuners,
        "metrics": list(METRIC_FIELDS),
        "groups": out_groups,
        "pvalues": pvalues,
        "cost": cost,
        "cost_pvalues": cost_pvalues,
        "convergence": convergence,
    }


# -- lookups on a comparison (for renderers) ----------------------------------------------------


def group(cmp: dict, tuner: str, scenario: str, wind: bool) -> dict | None:
    """The group of one tuner × scenario × wind, or None when it has no flights."""
    return next((g for g in cmp["groups"] if (g["tuner"], g["scenario"], g["wind"]) == (tuner, scenario, wind)),
                None)


def pvalue(cmp: dict, scenario: str, wind: bool, metric: str, a: str, b: str) -> float | None:
    """The two-sided rank-sum p-value of ``a`` vs ``b`` (symmetric, so either order)."""
    pair = {a, b}
    for p in cmp["pvalues"]:
        if (p["scenario"], p["wind"], p["metric"]) == (scenario, wind, metric) and {p["a"], p["b"]} == pair:
            return p["p"]
    return None


def cost_pvalue(cmp: dict, a: str, b: str) -> float | None:
    pair = {a, b}
    return next((p["p"] for p in cmp["cost_pvalues"] if {p["a"], p["b"]} == pair), None)


def values(summary: dict) -> list[float | None]:
    """The raw values of one summary, in order."""
    return [v["value"] for v in summary["values"]]
