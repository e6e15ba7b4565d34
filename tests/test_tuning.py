"""eq. 6, divergence penalties, tune(): determinism, robust tuning, exact resume."""

from __future__ import annotations

import json

import numpy as np
import pytest

from quadtune import Objective, tune
from quadtune.control import UPPER_BOUNDS
from quadtune.sim.exits import ExitReason
from quadtune.tuning import DIVERGENCE_PENALTY, UNSTABLE_PENALTY


def test_zero_gains_hover_cost_is_exact():
    """Zero gains: U_z = m g, the vehicle hovers at the origin; errors (1, 0.5, 1) for 10 s give
    ITAE = Σ e·T²/2 = 2.5·50 = 125 and no overshoot past the set-point (the plain eq. 6: zero gains
    are marginal at hover, and stability-aware tuning would reject them)."""
    cost = Objective("step", require_stable=False)(np.zeros((1, 18)))
    assert cost[0] == pytest.approx(125.0, rel=1e-12)


def test_diverging_candidates_get_finite_ordered_penalties():
    rng = np.random.default_rng(0)
    pop = rng.random((64, 18)) * UPPER_BOUNDS * 3  # mostly wild gains
    pop[0] = np.full(18, 1e6)
    pop[1] = np.full(18, np.inf)
    pop[2] = np.full(18, np.nan)
    cost = Objective(["step", "circle"], [None, 1], require_stable=False)(pop)
    assert np.all(np.isfinite(cost))
    assert np.all(cost[:3] >= DIVERGENCE_PENALTY)
    assert np.all(cost <= 2 * DIVERGENCE_PENALTY)
    # stability-aware: the unstable ones (NaN and inf gains included) are rejected unflown, finite
    aware = Objective(["step", "circle"], [None, 1]).evaluate(pop)
    assert np.all(np.isfinite(aware.cost)) and np.all(aware.cost[aware.rejected != 0] >= UNSTABLE_PENALTY)
    assert np.all(aware.rejected[:3] == ExitReason.UNSTABLE)


def test_tune_is_deterministic_and_records_everything():
    a = tune("fpa", "step", population=16, iterations=6, seed=5)
    b = tune("fpa", "step", population=16, iterations=6, seed=5)
    np.testing.assert_array_equal(a.gains, b.gains)
    assert a.cost == b.cost and a.best_history == b.best_history
    assert a.evaluations == 96 and len(a.best_history) == len(a.mean_history) == 6
    assert a.gains.shape == (18,) and np.all(a.gains >= 0) and np.all(a.gains <= UPPER_BOUNDS)
    assert a.cost == pytest.approx(Objective("step")(a.gains[None])[0])
    assert a.config["hyper"]["p"] == 0.8 and a.config["objective"]["alpha"] == 10.0
    json.dumps(a.to_dict())


@pytest.mark.parametrize("algorithm", ["fpa", "pso", "cmaes", "de", "random"])
def test_tune_resume_equals_uninterrupted(algorithm):
    kwargs = dict(population=12, iterations=8, seed=2, scenario=["step", "circle"], wind=[None, 3], duration=4.0)
    full = tune(algorithm, **kwargs)
    saved = {}

    def stop_after_three(info):
        if info.iteration == 2:
            saved["state"] = json.loads(json.dumps(info.optimizer.state_dict()))
            return True  # "crash"
        return False

    partial = tune(algorithm, callback=stop_after_three, **kwargs)
    assert len(partial.best_history) == 3
    resumed = tune(algorithm, state=saved["state"], **kwargs)
    np.testing.assert_array_equal(resumed.gains, full.gains)
    assert resumed.cost == full.cost and resumed.best_history == full.best_history
    assert resumed.evaluations == full.evaluations


def test_robust_objective_is_the_mean(stable_gains):
    g = stable_gains[None]
    both = Objective(["step", "circle"], [None])(g)[0]
    assert both == pytest.approx((Objective("step")(g)[0] + Objective("circle")(g)[0]) / 2)


def test_tune_rejects_bad_input():
    with pytest.raises(ValueError):
        tune("fpa", "square", population=8, iterations=2)
    with pytest.raises(ValueError):
        tune("fpa", population=8, iterations=2, hyper={"bogus": 1})
