"""The one comparison of tuning runs over seeds (docs/api.md "Comparison"): runs grouped by set-up
(``quadtune.setups``), summaries per set-up × scenario × wind, rank-sum p-values and effect sizes
between tuners compared fairly, the paper's values, convergence curves.

A set-up is a run's whole configuration except its seed: runs of one set-up are repeats of one
experiment, and never pool with another set-up's. Two set-ups are compared only on the same problem
(scenarios, wind, α, bounds, model, engine… — gains tuned on different objectives answer different
questions) at the same evaluation budget (population × iterations); every other pair is listed as
not comparable, with the reason. A repeated (set-up, seed) is one experiment run twice: the earliest
job counts, the others are listed as ``duplicates``.

Pure: it takes ``JobOutcome`` records (what a succeeded job left in the store) and returns JSON-able
data. The service's compare endpoints (``quadtune.store.comparison.compare_jobs`` loads the records)
and the paper report (``quadtune.paper``) both render this one result, so the dashboard and the
report cannot disagree about a number.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass, field
from itertools import combinations
from typing import Any

import numpy as np

from quadtune.names import METRIC_FIELDS
from quadtune.reference import paper_values
from quadtune.setups import Problem, Setup, Tuner, not_comparable_reason, problem_labels, setup_names
from quadtune.stats import (
    compare_samples,
    expected_running_time,
    first_hit,
    fixed_target_ecdf,
    friedman,
    kruskal_dunn,
    relative_targets,
    summarize,
)


@dataclass(frozen=True)
class JobOutcome:
    """One succeeded job: its identity, set-up, tuned result, per-flight metric rows and convergence."""

    job_id: int
    algorithm: str
    tuning_scenario: str  # the set-up's scenario label (``quadtune.setups.scenario_label``): "circle", "step+wind"
    seed: int
    cost: float  # final best J (eq. 6)
    gains: tuple[float, ...]
    evaluations: tuple[dict, ...] = ()  # {scenario, wind, wind_seed, diverged, METRIC_FIELDS...}, stored order
    best_history: tuple[float, ...] = ()  # best J after each iteration
    mean_history: tuple[float, ...] = ()
    wall_s: float = 0.0  # tuning time of the job (elapsed_s in the store)
    extra: dict = field(default_factory=dict, compare=False)
    setup: Setup | None = None  # ``quadtune.setups.setup_of`` of its config; None: the scenario label alone
    evaluation_history: tuple[int, ...] = ()  # objective evaluations done after each iteration

    def the_setup(self) -> Setup:
        """Its set-up; an outcome made without one (tests, old callers) is known by its algorithm and
        scenario label only."""
        if self.setup is not None:
            return self.setup
        return Setup(Problem((("scenarios", f'"{self.tuning_scenario}"'),), self.tuning_scenario),
                     Tuner(self.algorithm, 0, 0))


def _unique(outcomes: Sequence[JobOutcome]) -> tuple[list[JobOutcome], list[dict]]:
    """The outcomes with each (set-up, seed) once — the earliest job (lowest id) — and the repeats."""
    first: dict[tuple[Setup, int], JobOutcome] = {}
    repeats: dict[tuple[Setup, int], list[int]] = defaultdict(list)
    for j in sorted(outcomes, key=lambda o: o.job_id):
        key = (j.the_setup(), j.seed)
        if key in first:
            repeats[key].append(j.job_id)
        else:
            first[key] = j
    kept = [j for j in outcomes if first[(j.the_setup(), j.seed)] is j]
    return kept, [{"setup_key": su.key, "seed": seed, "kept": first[(su, seed)].job_id, "dropped": ids}
                  for (su, seed), ids in repeats.items()]


def _summary(values: list[tuple[int, int, float | None]]) -> dict:
    out: dict[str, Any] = dict(summarize([v for _, _, v in values]))
    out["values"] = [{"job_id": j, "seed": sd, "value": v} for j, sd, v in values]
    return out


def compare(outcomes: Sequence[JobOutcome]) -> dict:
    """Every number the compare page and the report tables show, from the jobs' outcomes.

    Values inside a summary are in the order of ``outcomes`` (callers pass them by job id, which is
    seed order inside an experiment)."""
    loaded = list(outcomes)
    jobs, duplicates = _unique(loaded)
    setup_of = {j.job_id: j.the_setup() for j in jobs}
    setups = list(dict.fromkeys(setup_of.values()))
    names = setup_names(setups)
    labels = problem_labels(list(dict.fromkeys(s.problem for s in setups)))
    by_name = {names[s]: s for s in setups}
    name = {j.job_id: names[setup_of[j.job_id]] for j in jobs}
    tuners = sorted(by_name)
    for d in duplicates:
        d["setup"] = next(n for n, su in by_name.items() if su.key == d["setup_key"])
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
            "tuner": t, "algorithm": first.algorithm, "tuning_scenario": labels[by_name[t].problem],
            "scenario": scen, "wind": wind, "job_ids": [j.job_id for j, _ in rows], "seeds": [j.seed for j, _ in rows],
            "diverged": sum(bool(row["diverged"]) for _, row in rows),
            "metrics": metrics, "paper": {} if wind else paper_values(first.algorithm, scen),
        })

    def comparable(a: str, b: str) -> bool:
        return not_comparable_reason(by_name[a], by_name[b]) is None

    def pairs(present):
        return [(a, b) for a, b in combinations(sorted(present), 2) if comparable(a, b)]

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
    multi = _kruskal_dunn(tuners, by_name, labels, cost, per_metric)
    ranks = _friedman(setups, names, labels, cost)
    not_comparable = [{"a": a, "b": b, "reason": reason} for a, b in combinations(tuners, 2)
                      if (reason := not_comparable_reason(by_name[a], by_name[b])) is not None]
    convergence = {
        t: [{"job_id": j.job_id, "seed": j.seed, "best_cost": list(j.best_history),
             "mean_cost": list(j.mean_history), "evaluations": list(j.evaluation_history)} for j in mine]
        for t, mine in by_tuner.items()
    }
    problems = list(dict.fromkeys(su.problem for su in setups))
    return {
        "job_ids": [j.job_id for j in loaded],
        "tuners": tuners,
        "tuner_info": {t: {"algorithm": by_name[t].tuner.algorithm, "tuning_setup": labels[by_name[t].problem],
                           "setup_key": by_name[t].key, "problem_key": by_name[t].problem.key,
                           **by_name[t].tuner.as_dict(),
                           "job_ids": [j.job_id for j in by_tuner[t]], "seeds": [j.seed for j in by_tuner[t]]}
                       for t in tuners},
        "tuning_setups": sorted({labels[p] for p in problems}),
        "problems": [{"key": p.key, "label": labels[p], "fields": p.as_dict(),
                      "tuners": [t for t in tuners if by_name[t].problem == p]} for p in problems],
        "duplicates": duplicates,
        "not_comparable": not_comparable,
        "metrics": list(METRIC_FIELDS),
        "groups": out_groups,
        "pvalues": pvalues,
        "cost": cost,
        "cost_pvalues": cost_pvalues,
        "kruskal": multi,
        "friedman": ranks,
        "anytime": [_anytime(labels[p], [(t, by_tuner[t]) for t in tuners if by_name[t].problem == p])
                    for p in problems],
        "convergence": convergence,
    }


def _kruskal_dunn(tuners: list[str], by_name: dict[str, Setup], labels: dict[Problem, str], cost: dict,
                  per_metric: dict[tuple[str, bool, str], dict[str, list]]) -> list[dict]:
    """Three or more set-ups on one problem at one budget: Kruskal–Wallis and Dunn's Holm-corrected
    pairs (``quadtune.stats.kruskal_dunn``) on the final J and on every metric of every flight."""
    classes: dict[tuple[Problem, int], list[str]] = defaultdict(list)
    for t in tuners:
        classes[(by_name[t].problem, by_name[t].tuner.budget)].append(t)
    out = []
    for (problem, budget), names in classes.items():
        if len(names) < 3:
            continue
        measures: list[tuple[str, str | None, bool | None, dict]] = [
            ("cost", None, None, {t: values(cost[t]) for t in names})]
        for (flight, windy, m), vals in sorted(per_metric.items()):
            present = {t: vals[t] for t in names if t in vals}
            if len(present) >= 3:
                measures.append((m, flight, windy, present))
        for metric, scen, wind, samples in measures:
            kd = kruskal_dunn(samples)
            if kd is not None:
                out.append({"problem": labels[problem], "budget": budget, "metric": metric, "scenario": scen,
                            "wind": wind, **kd})
    return out


def _friedman(setups: list[Setup], names: dict[Setup, str], labels: dict[Problem, str], cost: dict) -> list[dict]:
    """Across problems (the blocks), per budget: the Friedman test of the tuners that ran on at least
    two problems, over the problems on which all of them ran, on each set-up's median final J
    (``quadtune.stats.friedman``: mean ranks, Nemenyi's critical difference, CD-diagram cliques)."""
    blank = Problem((), "")
    tuner_names = setup_names([Setup(blank, su.tuner) for su in setups])
    label = {su.tuner: tuner_names[Setup(blank, su.tuner)] for su in setups}
    median = {(su.problem, su.tuner): cost[names[su]]["median"] for su in setups}
    out = []
    for budget in sorted({su.tuner.budget for su in setups}):
        mine = [su for su in setups if su.tuner.budget == budget]
        problems = list(dict.fromkeys(su.problem for su in mine))
        tuners = [t for t in dict.fromkeys(su.tuner for su in mine)
                  if sum((p, t) in median for p in problems) >= 2]
        blocks = [p for p in problems if all(median.get((p, t)) is not None for t in tuners)]
        if len(tuners) < 2 or len(blocks) < 2:
            continue
        table = [[median[(p, t)] for t in tuners] for p in blocks]
        result = friedman(table, [label[t] for t in tuners])
        if result is not None:
            out.append({"budget": budget, "tuners": [label[t] for t in tuners], "problems": [labels[p] for p in blocks],
                        "values": table, **result})
    return out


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
    None when the two were not compared (not comparable set-ups, or no flights)."""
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
    """The set-up name of ``algorithm`` on the problem labelled ``setup`` in this comparison (None
    when absent; the first by name when several budgets or hyper-parameters share the problem)."""
    return next((t for t, info in cmp["tuner_info"].items()
                 if info["algorithm"] == algorithm and info["tuning_setup"] == setup), None)


def values(summary: dict) -> list[float | None]:
    """The raw values of one summary, in order."""
    return [v["value"] for v in summary["values"]]


TARGET_EXPONENTS = (1, 2, 3, 4)  # targets J_best·(1 + 10⁻ᵏ)


def _spent(j: JobOutcome) -> list[float]:
    """Evaluations after each iteration (stored; else one per iteration, for hand-made outcomes)."""
    if len(j.evaluation_history) == len(j.best_history):
        return [float(e) for e in j.evaluation_history]
    per = j.the_setup().tuner.population or 1
    return [float(per * (i + 1)) for i in range(len(j.best_history))]


def _anytime(label: str, setups: list[tuple[str, list[JobOutcome]]]) -> dict:
    """Anytime performance on one problem, as COCO and IOHprofiler report it: per set-up the median
    best J so far and its inter-quartile band by evaluations; targets relative to the best final J
    any compared run found on the problem; per set-up and target the runs' first hits, the
    fixed-target ECDF over all targets, and the expected running time (``quadtune.stats``)."""
    finals = [j.cost for _, runs in setups for j in runs if math.isfinite(j.cost)]
    j_best = min(finals) if finals else None
    targets = relative_targets(j_best, TARGET_EXPONENTS) if j_best is not None else []
    out = {}
    for name, runs in setups:
        curves = [(np.asarray(_spent(j)), np.asarray([np.nan if b is None else b for b in j.best_history], float))
                  for j in runs if j.best_history]
        if not curves:
            continue
        n = min(len(c[1]) for c in curves)
        x = curves[0][0][:n]
        ys = np.vstack([c[1][:n] for c in curves])
        ys = np.where(np.isfinite(ys), ys, np.nan)
        with np.errstate(all="ignore"):
            q25, med, q75 = (np.nanpercentile(ys, q, axis=0) if np.isfinite(ys).any() else np.full(n, np.nan)
                             for q in (25, 50, 75))
        hits = [[first_hit(e.tolist(), b.tolist(), t) for t in targets] for e, b in curves]
        spent = [float(e[-1]) for e, _ in curves]
        grid = sorted({float(v) for e, _ in curves for v in e})
        out[name] = {
            "runs": len(curves), "evaluations": [float(v) for v in x],
            "median": [_num(v) for v in med], "q25": [_num(v) for v in q25], "q75": [_num(v) for v in q75],
            "hits": [[h for h in run] for run in hits],
            "ecdf": {"evaluations": grid, "fraction": fixed_target_ecdf(hits, grid)},
            "ert": [expected_running_time([run[k] for run in hits], spent) for k in range(len(targets))],
            "successes": [sum(run[k] is not None for run in hits) for k in range(len(targets))],
        }
    return {"problem": label, "j_best": j_best, "target_exponents": list(TARGET_EXPONENTS), "targets": targets,
            "setups": out}


def _num(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None
