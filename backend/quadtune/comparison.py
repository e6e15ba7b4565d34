"""The one comparison of tuning runs over seeds (docs/api.md "Comparison"): summaries per tuner ×
scenario × wind, rank-sum p-values and effect sizes between algorithms tuned the same way, the
paper's values, convergence curves.

Tuners are compared only within one tuning set-up (FPA vs PSO vs CMA-ES on circle-tuned gains, never
fpa@circle vs fpa@step): gains tuned on different objectives answer different questions.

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
from typing import Any

from quadtune.names import METRIC_FIELDS
from quadtune.reference import paper_values
from quadtune.stats import compare_samples, summarize


@dataclass(frozen=True)
class JobOutcome:
    """One succeeded job: its identity, tuned result, per-flight metric rows and convergence curve."""

    job_id: int
    algorithm: str
    tuning_scenario: str  # the tuning set-up: ``tuning_setup(scenarios, wind_seeds)``, e.g. "circle", "step+wind"
    seed: int
    cost: float  # final best J (eq. 6)
    gains: tuple[float, ...]
    evaluations: tuple[dict, ...] = ()  # {scenario, wind, wind_seed, diverged, METRIC_FIELDS...}, stored order
    best_history: tuple[float, ...] = ()  # best J after each iteration
    mean_history: tuple[float, ...] = ()
    wall_s: float = 0.0  # tuning time of the job (elapsed_s in the store)
    extra: dict = field(default_factory=dict, compare=False)


def tuning_setup(scenarios: Sequence[str], wind_seeds: Sequence[int] = ()) -> str:
    """The name of a tuning set-up: its scenario names joined by "+", and "+wind" when it was tuned
    under wind (robust tuning), so that a step-tuned and a step-under-wind-tuned job are never pooled."""
    name = "+".join(scenarios)
    return f"{name}+wind" if wind_seeds else name


def tuner_name(job: JobOutcome, several_tuning_scenarios: bool) -> str:
    """The compared unit: the algorithm, or ``algorithm@scenario`` when jobs were tuned on several."""
    return f"{job.algorithm}@{job.tuning_scenario}" if several_tuning_scenarios else job.algorithm


def _summary(values: list[tuple[int, int, float | None]]) -> dict:
    out: dict[str, Any] = dict(summarize([v for _, _, v in values]))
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
    setup_of = {name[j.job_id]: j.tuning_scenario for j in jobs}
    algorithm_of = {name[j.job_id]: j.algorithm for j in jobs}

    def pairs(names):
        return [(a, b) for a, b in combinations(sorted(names), 2) if setup_of[a] == setup_of[b]]

    pvalues = [
        {"scenario": scen, "wind": wind, "metric": m, "a": a, "b": b, **compare_samples(vals[a], vals[b])}
        for (scen, wind, m), vals in sorted(per_metric.items())
        for a, b in pairs(vals)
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
        {"a": a, "b": b, **compare_samples(values(cost[a]), values(cost[b]))}
        for a, b in pairs(cost)
    ]
    convergence = {
        t: [{"job_id": j.job_id, "seed": j.seed, "best_cost": list(j.best_history),
             "mean_cost": list(j.mean_history)} for j in mine]
        for t, mine in by_tuner.items()
    }
    return {
        "job_ids": [j.job_id for j in jobs],
        "tuners": tuners,
        "tuner_info": {t: {"algorithm": algorithm_of[t], "tuning_setup": setup_of[t]} for t in tuners},
        "tuning_setups": sorted(set(setup_of.values())),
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


def _oriented(entry: dict | None, a: str) -> dict | None:
    """A pair entry as seen from ``a``: A is P(a lower), the median difference is a − b."""
    if entry is None or entry["a"] == a:
        return entry
    md = entry["median_diff"]
    flip = {"diff": None if md["diff"] is None else -md["diff"],
            "low": None if md["high"] is None else -md["high"], "high": None if md["low"] is None else -md["low"]}
    a_lower = entry["a_lower"]
    return {**entry, "a": entry["b"], "b": entry["a"], "n": entry["n"][::-1],
            "a_lower": None if a_lower is None else 1.0 - a_lower, "median_diff": flip}


def pair_stats(cmp: dict, scenario: str, wind: bool, metric: str, a: str, b: str) -> dict | None:
    """p-value, smallest reachable p, A = P(a lower) and median difference a − b of one metric, or
    None when the two were not compared (different tuning set-ups, or no flights)."""
    pair = {a, b}
    entry = next((p for p in cmp["pvalues"]
                  if (p["scenario"], p["wind"], p["metric"]) == (scenario, wind, metric) and {p["a"], p["b"]} == pair),
                 None)
    return _oriented(entry, a)


def cost_pair_stats(cmp: dict, a: str, b: str) -> dict | None:
    pair = {a, b}
    return _oriented(next((p for p in cmp["cost_pvalues"] if {p["a"], p["b"]} == pair), None), a)


def pvalue(cmp: dict, scenario: str, wind: bool, metric: str, a: str, b: str) -> float | None:
    """The two-sided rank-sum p-value of ``a`` vs ``b`` (symmetric, so either order)."""
    entry = pair_stats(cmp, scenario, wind, metric, a, b)
    return None if entry is None else entry["p"]


def tuner_for(cmp: dict, algorithm: str, setup: str) -> str | None:
    """The tuner name of ``algorithm`` tuned on ``setup`` in this comparison (None when absent)."""
    return next((t for t, info in cmp["tuner_info"].items()
                 if info["algorithm"] == algorithm and info["tuning_setup"] == setup), None)


def values(summary: dict) -> list[float | None]:
    """The raw values of one summary, in order."""
    return [v["value"] for v in summary["values"]]
