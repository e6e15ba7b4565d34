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


def test_first_hit_ert_and_ecdf_on_hand_made_curves():
    from quadtune.stats import expected_running_time, first_hit, fixed_target_ecdf, relative_targets

    assert relative_targets(2.0) == pytest.approx([2.2, 2.02, 2.002, 2.0002])
    evals = [10, 20, 30, 40]
    assert first_hit(evals, [5.0, 3.0, 2.5, 2.0], 3.0) == 20.0 and first_hit(evals, [5.0, 4.0, 4.0, 4.0], 3.0) is None
    # ERT (COCO): two runs hit at 20 and 40, a third spends its 40 without: (20 + 40 + 40) / 2
    assert expected_running_time([20.0, 40.0, None], [40.0, 40.0, 40.0]) == pytest.approx(50.0)
    assert expected_running_time([None, None], [40.0, 40.0]) is None
    # two runs × two targets: hits (10, 30) and (20, never) -> 1/4 at 10, 2/4 at 20, 3/4 at 30 and 40
    assert fixed_target_ecdf([[10.0, 30.0], [20.0, None]], [10, 20, 30, 40]) == [0.25, 0.5, 0.75, 0.75]


def test_anytime_per_problem_from_the_runs_curves():
    # fpa: best J 4 → 2 → 1 and 3 → 1.5 → 1.05; pso: 5 → 4 → 3 and 6 → 5 → 1.001; 8 evaluations an iteration
    e = (8, 16, 24)
    jobs = [outcome(1, "fpa", 0, 1.0, best=(4.0, 2.0, 1.0), evals=e),
            outcome(2, "fpa", 1, 1.05, best=(3.0, 1.5, 1.05), evals=e),
            outcome(3, "pso", 0, 3.0, best=(5.0, 4.0, 3.0), evals=e),
            outcome(4, "pso", 1, 1.001, best=(6.0, 5.0, 1.001), evals=e)]
    (a,) = compare(jobs)["anytime"]
    assert a["problem"] == "step" and a["j_best"] == 1.0
    assert a["targets"] == pytest.approx([1.1, 1.01, 1.001, 1.0001])
    fpa, pso = a["setups"]["fpa"], a["setups"]["pso"]
    assert fpa["evaluations"] == [8, 16, 24] and fpa["median"] == pytest.approx([3.5, 1.75, 1.025])
    assert fpa["q25"] == pytest.approx([3.25, 1.625, 1.0125]) and fpa["q75"] == pytest.approx([3.75, 1.875, 1.0375])
    # fpa reaches 1.1 in both runs (24, 24), 1.01 … 1.0001 only in run 0 (at 24)
    assert fpa["hits"] == [[24.0, 24.0, 24.0, 24.0], [24.0, None, None, None]]
    assert fpa["successes"] == [2, 1, 1, 1] and fpa["ert"] == pytest.approx([24.0, 48.0, 48.0, 48.0])
    assert fpa["ecdf"] == {"evaluations": [8.0, 16.0, 24.0], "fraction": [0.0, 0.0, 5 / 8]}
    # pso reaches 1.1, 1.01 and 1.001 in run 1 only, at 24; never 1.0001
    assert pso["successes"] == [1, 1, 1, 0] and pso["ert"] == pytest.approx([48.0, 48.0, 48.0, None])


def test_the_report_renders_the_anytime_and_rank_tables():
    from quadtune.paper.tables import View, anytime_table, friedman_table, kruskal_table

    e = (8, 16)
    jobs = [outcome(10 * k + s, alg, s, 1.0 + k + s, scenario=sc, best=(5.0, 1.0 + k + s), evals=e)
            for k, alg in enumerate(("fpa", "pso", "cmaes")) for s in (0, 1) for sc in ("step", "circle")]
    jobs = [o.__class__(**{**o.__dict__, "job_id": i}) for i, o in enumerate(jobs)]
    v = View.of(compare(jobs), ["fpa", "pso", "cmaes"], 2)
    t = anytime_table(v)
    fpa = next(r for r in t.rows if r[:2] == ["step", "fpa · step"])
    assert fpa[2] == "1" and fpa[3] == "32 (1/2)"  # seed 0 reaches 1.1 at 16, seed 1 spends its 16: 32 / 1
    assert next(r for r in t.rows if r[1] == "cmaes · step")[3] == "— (0/2)"
    assert sorted(r[0] for r in kruskal_table(v).rows) == ["circle", "step"]
    f = friedman_table(v).rows[0]
    assert f[0] == "step, circle" and f[4] == "fpa 1.00, pso 2.00, cmaes 3.00"
