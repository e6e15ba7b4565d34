"""A run's set-up (``quadtune.setups``): the configuration except the seed, in a problem part and a
tuner part, generic over config fields, with names that show only what differs."""

from __future__ import annotations

from quadtune import setups
from quadtune.jobs.config import normalize_config
from quadtune.setups import not_comparable_reason, setup_names, setup_of


def cfg(alg="fpa", pop=8, it=4, seed=0, **kw):
    return normalize_config(alg, kw.pop("scenarios", ["step"]), pop, it, seed, **kw)


def test_the_seed_is_not_part_of_the_set_up_and_everything_else_is():
    assert setup_of(cfg(seed=0)) == setup_of(cfg(seed=7))
    base = setup_of(cfg())
    assert setup_of(cfg(alpha=5.0)).problem != base.problem and setup_of(cfg(alpha=5.0)).tuner == base.tuner
    assert setup_of(cfg(pop=16)).problem == base.problem and setup_of(cfg(pop=16)).tuner != base.tuner
    assert setup_of(cfg(hyper={"p": 0.5})).tuner != base.tuner
    assert setup_of(cfg(wind_seeds=[1])).problem.scenario_label == "step+wind"
    # a field another change adds to the config separates problems without a change in setups.py
    assert setup_of({**cfg(), "stability_aware": True}).problem != base.problem
    # the engine version is part of the problem: jobs of two engines never pool
    assert setup_of(cfg(), engine_version=2).problem != setup_of(cfg(), engine_version=1).problem
    assert setup_of(cfg()) == setup_of(cfg(), engine_version=1)  # absent: engine 1


def test_a_config_stored_before_a_field_existed_reads_the_value_it_ran_with(monkeypatch):
    # the vehicle: a job from before jobs had one flew the paper model, as a new default job does
    old = {k: v for k, v in cfg().items() if k != "vehicle"}
    assert setup_of(old) == setup_of(cfg())
    assert setup_of({**old, "vehicle": {**cfg()["vehicle"], "attitude_input": "torque"}}) != setup_of(old)
    monkeypatch.setitem(setups.ABSENT_FIELDS, "stability_aware", False)
    assert setup_of(old) == setup_of({**old, "stability_aware": False})
    assert setup_of({**old, "stability_aware": True}) != setup_of(old)


def test_names_show_only_what_differs():
    s = [setup_of(c) for c in (cfg(), cfg(pop=16, it=8), cfg(alpha=5.0), cfg("pso"))]
    assert list(setup_names(s).values()) == ["fpa", "fpa · 16 × 8", "fpa · α 5", "pso"]
    by_scenario = [setup_of(cfg(a, scenarios=[sc])) for a in ("fpa", "pso") for sc in ("step", "circle")]
    assert list(setup_names(by_scenario).values()) == ["fpa · step", "fpa · circle", "pso · step", "pso · circle"]
    winds = [setup_of(cfg(wind_seeds=[1, 2])), setup_of(cfg(wind_seeds=[3, 4])), setup_of(cfg())]
    assert list(setup_names(winds).values()) == ["fpa · step+wind · wind [1,2]", "fpa · step+wind · wind [3,4]",
                                                 "fpa · step"]
    hyper = [setup_of(cfg(hyper={"p": 0.5})), setup_of(cfg(alpha=5.0, hyper={"p": 0.5})), setup_of(cfg())]
    # the most common value of a field goes unnamed (p 0.5 here: two of the three set-ups)
    assert list(setup_names(hyper).values()) == ["fpa", "fpa · α 5", "fpa · p 0.8"]


def test_set_ups_are_compared_on_one_problem_at_equal_budgets():
    fpa, pso = setup_of(cfg()), setup_of(cfg("pso"))
    assert not_comparable_reason(fpa, pso) is None
    assert not_comparable_reason(setup_of(cfg("cmaes", pop=16, it=2)), fpa) is None  # 32 evaluations each
    assert not_comparable_reason(fpa, setup_of(cfg(pop=16, it=8))) == (
        "different budgets: 32 vs 128 evaluations (8 × 4 vs 16 × 8)")
    assert not_comparable_reason(fpa, setup_of(cfg(alpha=5.0))) == "different problems (alpha 10.0 vs 5.0)"
