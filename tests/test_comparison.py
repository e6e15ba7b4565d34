"""quadtune.comparison on hand-made outcomes: multi-tuner tests on one problem, Friedman across
problems, and anytime performance (convergence bands, fixed-target ECDFs, ERT)."""

from __future__ import annotations

import pytest
from scipy import stats as sps

from quadtune.comparison import JobOutcome, compare
from quadtune.jobs.config import normalize_config
from quadtune.setups import setup_of


def outcome(job_id, alg, seed, cost, scenario="step", pop=8, it=4, best=(), evals=()):
    su = setup_of(normalize_config(alg, [scenario], pop, it, seed))
    rows = ({"scenario": "step", "wind": False, "wind_seed": None, "diverged": False, "rmse": cost},)
    return JobOutcome(job_id=job_id, algorithm=alg, tuning_scenario=su.problem.scenario_label, seed=seed, cost=cost,
                      gains=(0.0,) * 18, evaluations=rows, setup=su, best_history=tuple(best),
                      evaluation_history=tuple(evals))


def test_three_tuners_on_one_problem_get_kruskal_wallis_and_dunn():
    costs = {"fpa": [1.0, 2.0, 3.0], "pso": [4.0, 5.0, 6.0], "cmaes": [7.0, 8.0, 9.0]}
    jobs = [outcome(10 * k + s, alg, s, c) for k, (alg, cs) in enumerate(costs.items()) for s, c in enumerate(cs)]
    jobs.append(outcome(99, "de", 0, 0.5, pop=16))  # another budget: not in the test
    cmp = compare(jobs)
    kw = next(e for e in cmp["kruskal"] if e["metric"] == "cost")
    assert kw["problem"] == "step" and kw["budget"] == 32 and set(kw["n"]) == {"fpa", "pso", "cmaes"}
    assert kw["h"] == pytest.approx(sps.kruskal(*costs.values()).statistic)
    assert {(d["a"], d["b"]) for d in kw["dunn"]} == {("cmaes", "fpa"), ("cmaes", "pso"), ("fpa", "pso")}
    rmse = next(e for e in cmp["kruskal"] if e["metric"] == "rmse")
    assert rmse["scenario"] == "step" and rmse["wind"] is False and rmse["h"] == kw["h"]
    assert "de · 16 × 4" in cmp["tuners"]
    assert all(e["reason"].startswith("different budgets") for e in cmp["not_comparable"])
    assert len(cmp["not_comparable"]) == 3


def test_friedman_ranks_tuners_across_problems():
    # medians over seeds: step fpa 1 < pso 2 < cmaes 3; circle fpa 1 < cmaes 2 < pso 3; lemniscate the same as step
    med = {"step": (1, 2, 3), "circle": (1, 3, 2), "lemniscate": (1, 2, 3)}
    jobs, i = [], 0
    for scen, vals in med.items():
        for alg, v in zip(("fpa", "pso", "cmaes"), vals, strict=True):
            for seed in (0, 1):
                i += 1
                jobs.append(outcome(i, alg, seed, v + 0.1 * seed, scenario=scen))
    cmp = compare(jobs)
    (f,) = cmp["friedman"]
    assert f["budget"] == 32 and f["problems"] == ["step", "circle", "lemniscate"] and f["k"] == 3
    assert f["tuners"] == ["fpa", "pso", "cmaes"]
    assert f["mean_ranks"] == pytest.approx({"fpa": 1.0, "pso": 7 / 3, "cmaes": 8 / 3})
    ref = sps.friedmanchisquare(*zip(*f["values"], strict=True))
    assert f["chi2"] == pytest.approx(ref.statistic) and f["p"] == pytest.approx(ref.pvalue)
    assert f["values"][1] == pytest.approx([1.05, 3.05, 2.05])  # median over two seeds
