"""Comparison of succeeded jobs over seeds (docs/api.md "Comparison"): summaries per tuner ×
scenario × wind, rank-sum p-values between tuners, the paper's values, convergence curves."""

from __future__ import annotations

from collections import defaultdict
from itertools import combinations

from sqlalchemy.orm import Session

from quadtune.evaluation import METRIC_FIELDS
from quadtune.reference import paper_values
from quadtune.stats import ranksum_pvalue, summarize
from quadtune.store import repository as repo
from quadtune.store.models import Job


def _summary(values: list[tuple[int, int, float | None]]) -> dict:
    out = summarize([v for _, _, v in values])
    out["values"] = [{"job_id": j, "seed": sd, "value": v} for j, sd, v in values]
    return out


def compare_jobs(s: Session, job_ids: list[int]) -> dict:
    jobs, _ = repo.list_jobs(s, ids=job_ids, status="succeeded", limit=10_000, newest_first=False)
    tuning_scenarios = {j.scenario for j in jobs}

    def tuner(j: Job) -> str:
        return j.algorithm if len(tuning_scenarios) <= 1 else f"{j.algorithm}@{j.scenario}"

    by_id = {j.id: j for j in jobs}
    tuners = sorted({tuner(j) for j in jobs})
    groups: dict[tuple[str, str, bool], list] = defaultdict(list)
    for row in repo.evaluations(s, list(by_id)):
        groups[(tuner(by_id[row.job_id]), row.scenario, bool(row.wind))].append(row)

    out_groups = []
    per_metric: dict[tuple[str, bool, str], dict[str, list]] = defaultdict(dict)
    for (t, scen, wind), rows in sorted(groups.items()):
        job = by_id[rows[0].job_id]
        metrics = {}
        for m in METRIC_FIELDS:
            vals = [(r.job_id, by_id[r.job_id].seed, getattr(r, m)) for r in rows]
            metrics[m] = _summary(vals)
            per_metric[(scen, wind, m)][t] = [v for _, _, v in vals]
        out_groups.append({
            "tuner": t, "algorithm": job.algorithm, "tuning_scenario": job.scenario, "scenario": scen, "wind": wind,
            "job_ids": [r.job_id for r in rows], "seeds": [by_id[r.job_id].seed for r in rows],
            "metrics": metrics, "paper": {} if wind else paper_values(job.algorithm, scen),
        })
    pvalues = [
        {"scenario": scen, "wind": wind, "metric": m, "a": a, "b": b, "p": ranksum_pvalue(vals[a], vals[b])}
        for (scen, wind, m), vals in sorted(per_metric.items())
        for a, b in combinations(sorted(vals), 2)
    ]
    cost: dict[str, list] = defaultdict(list)
    for j in jobs:
        cost[tuner(j)].append((j.id, j.seed, j.best_cost))
    curves: dict[str, list] = defaultdict(list)
    rows_by_job: dict[int, list[float]] = defaultdict(list)
    for r in repo.convergence(s, list(by_id)):
        rows_by_job[r.job_id].append(r.best_cost)
    for j in jobs:
        curves[tuner(j)].append({"job_id": j.id, "seed": j.seed, "best_cost": rows_by_job.get(j.id, [])})
    return {
        "job_ids": [j.id for j in jobs],
        "tuners": tuners,
        "metrics": list(METRIC_FIELDS),
        "groups": out_groups,
        "pvalues": pvalues,
        "cost": {t: _summary(v) for t, v in cost.items()},
        "convergence": dict(curves),
    }
