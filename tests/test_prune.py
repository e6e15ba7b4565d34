"""Exact early abandoning: pruned runs equal full runs bit for bit, the threshold rules hold at
their edges, a pruned flight is never a diverged one, and the exit reasons are the kernel's."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from quadtune import Objective, simulate, tune
from quadtune.optim import get_optimizer
from quadtune.scenarios import Step
from quadtune.sim import prepare, run_batch
from quadtune.sim.core import PARALLEL_MIN_BATCH, Pruning, threads_for
from quadtune.sim.exits import ExitReason
from quadtune.sim.kernel import N_OUT, OUT_COST, OUT_EXIT, OUT_STEPS, eq6_cost
from quadtune.tuning import DIVERGENCE_PENALTY

# Small and short, but robust (2 scenarios × 2 winds: pruning on the running sum over flights). The
# plain eq. 6: at this budget stability-aware tuning rejects nearly every candidate unflown, leaving
# little to prune (tests/test_hover.py checks pruning under it).
SMALL = dict(population=20, iterations=10, seed=4, scenario=["step", "circle"], wind=[None, 2], duration=3.0,
             require_stable=False)


def _same_run(a, b):
    np.testing.assert_array_equal(a.gains, b.gains)
    assert a.cost == b.cost
    assert a.best_history == b.best_history
    assert a.mean_history == b.mean_history
    assert a.evaluations == b.evaluations


@pytest.mark.parametrize("algorithm", ["fpa", "pso", "de", "random", "cmaes"])
def test_pruned_run_equals_full_run_bit_for_bit(algorithm):
    full = tune(algorithm, prune=False, **SMALL)
    pruned = tune(algorithm, **SMALL)
    _same_run(full, pruned)
    if algorithm == "cmaes":  # ranks every candidate: no threshold, nothing pruned
        assert pruned.steps_simulated == full.steps_simulated
    else:
        assert pruned.steps_simulated < full.steps_simulated
    assert full.config["prune"] is False and pruned.config["prune"] is True


@pytest.mark.parametrize("algorithm", ["fpa", "pso"])
def test_resumed_pruned_run_equals_full_run(algorithm):
    full = tune(algorithm, prune=False, **SMALL)
    uninterrupted = tune(algorithm, **SMALL)
    saved = {}

    def crash_after_two(info):
        if info.iteration == 1:
            saved["state"] = json.loads(json.dumps(info.optimizer.state_dict()))
            return True
        return False

    tune(algorithm, callback=crash_after_two, **SMALL)
    resumed = tune(algorithm, state=saved["state"], **SMALL)
    _same_run(full, resumed)
    assert resumed.steps_simulated == uninterrupted.steps_simulated


def test_the_kernel_composes_eq6_in_plain_ieee_order():
    """No fused multiply-add: the kernel's eq. 6 equals Python's float arithmetic."""
    rng = np.random.default_rng(1)
    for _ in range(200):
        acc = np.zeros(N_OUT)
        acc[:6] = rng.random(6) * 10.0 ** rng.integers(-3, 4, 6)
        alpha = float(rng.random() * 20)
        assert eq6_cost(acc, alpha) == (acc[0] + acc[1]) + acc[2] + alpha * ((acc[3] + acc[4]) + acc[5])


def test_cost_limits_split_exactly_where_the_bound_passes_the_threshold():
    """J > limit ⇔ (prior + min(J, floor)) / m > reject_above for every J ≥ 0, checked at the limit
    and the float after it, for means over 1–6 flights (where /m rounds) and edge thresholds."""
    rng = np.random.default_rng(2)
    n = 400
    for m in range(1, 7):
        prior = np.where(rng.random(n) < 0.2, 0.0, rng.random(n) * 50 * (m - 1))
        reject = (prior + rng.random(n) * 30) / m
        prior[1] = 1.0
        reject[:3] = [np.inf, 0.0, (prior[2] + DIVERGENCE_PENALTY) / m]  # never / at once / only the floor
        pruning = Pruning(reject, prior, DIVERGENCE_PENALTY, m)
        limit = pruning.cost_limits()
        finite = np.isfinite(limit)
        at = pruning.bound(np.where(finite, limit, 0.0))
        after = pruning.bound(np.where(finite, np.nextafter(limit, np.inf), 0.0))
        costs_can_be = finite & (limit >= 0.0)  # eq. 6 is never negative: below 0 it prunes at once
        assert not (at > reject)[costs_can_be].any() and (after > reject)[finite].all()
        assert not (pruning.bound(np.full(n, np.inf)) > reject)[~finite].any()
        assert limit[0] == np.inf and limit[2] == np.inf and limit[1] < 0.0


def test_threshold_edge_a_tie_is_not_pruned(stable_gains):
    """Strictly above, never at: a flight whose running bound equals reject_above goes on (FPA keeps
    a tie f == f_i), one float lower stops it at that very step — through a mean over three
    flights, where /3 rounds. A threshold equal to the exact cost flies everything to the end."""
    objective = Objective(["step", "circle", "lemniscate"], [None], duration=2.0)
    gains = np.stack([stable_gains, stable_gains * 1.3, stable_gains * 0.7])
    exact = objective.evaluate(gains)
    tie = objective.evaluate(gains, exact.cost)
    assert not tie.pruned.any() and tie.steps == exact.steps
    np.testing.assert_array_equal(tie.cost, exact.cost)
    cut = objective.evaluate(gains, exact.cost * 0.6)  # crossed somewhere mid-way
    assert cut.pruned.all() and np.all(cut.cost > exact.cost * 0.6) and np.all(cut.cost <= exact.cost)
    at_bound = objective.evaluate(gains, cut.cost)
    assert at_bound.steps > cut.steps
    assert np.all(at_bound.cost > cut.cost)
    just_below = objective.evaluate(gains, np.nextafter(cut.cost, -np.inf))
    assert just_below.steps == cut.steps and just_below.pruned.all()
    np.testing.assert_array_equal(just_below.cost, cut.cost)


def test_optimizer_thresholds_follow_their_acceptance_rules():
    lb, ub = np.zeros(3), np.ones(3)
    fpa = get_optimizer("fpa", lb, ub, population=4, iterations=3, seed=0)
    pso = get_optimizer("pso", lb, ub, population=4, iterations=3, seed=0)
    rnd = get_optimizer("random", lb, ub, population=4, iterations=3, seed=0)
    f0 = np.array([3.0, 1.0, 2.0, 5.0])
    for opt in (fpa, pso, rnd):
        assert opt.reject_above() is None  # iteration 0: nothing to compare with
        opt.tell(opt.ask(), f0)
        opt.ask()
    np.testing.assert_array_equal(fpa.reject_above(), f0)  # prune only when partial > f_i
    np.testing.assert_array_equal(pso.reject_above(), np.nextafter(f0, -np.inf))  # when partial ≥ pbest_f
    np.testing.assert_array_equal(rnd.reject_above(), np.nextafter(np.full(4, 1.0), -np.inf))  # ≥ best_f
    # FPA keeps a trial whose cost ties its member's; it drops one a hair above it.
    x = fpa.ask()
    fpa.tell(x, np.array([3.0, np.nextafter(1.0, 2.0), 2.0, 5.0]))
    np.testing.assert_array_equal(fpa.x[0], x[0])
    assert not np.array_equal(fpa.x[1], x[1])


def test_a_pruned_flight_is_never_counted_as_diverged(stable_gains):
    """A candidate that would diverge is cut first: it reports its small partial cost as a bound,
    not the 1e6 divergence penalty, and its exit reason is PRUNED."""
    setup = prepare("step", duration=4.0)
    gains = stable_gains * np.random.default_rng(3).uniform(0.2, 5.0, (64, 18))
    full, _, _ = run_batch(setup, gains, alpha=10.0, threads=1)
    diverging = full[:, OUT_EXIT] == ExitReason.TILT
    i = int(np.argmax(np.where(diverging, full[:, OUT_STEPS], -1)))  # the longest-lived diverging one
    assert diverging[i] and full[i, OUT_STEPS] > 20
    limit = np.array([0.5 * full[i, OUT_COST]])
    cut, _, _ = run_batch(setup, gains[i:i + 1], alpha=10.0, pruning=Pruning(limit, np.zeros(1), DIVERGENCE_PENALTY, 1))
    assert cut[0, OUT_EXIT] == ExitReason.PRUNED and cut[0, OUT_STEPS] < full[i, OUT_STEPS]
    assert limit[0] < cut[0, OUT_COST] <= full[i, OUT_COST]
    evaluated = Objective("step", duration=4.0, require_stable=False).evaluate(gains[i:i + 1], limit)
    assert evaluated.pruned[0] and evaluated.cost[0] == cut[0, OUT_COST] < DIVERGENCE_PENALTY
    assert Objective("step", duration=4.0, require_stable=False)(gains[i:i + 1])[0] >= DIVERGENCE_PENALTY
    assert not ExitReason.PRUNED.diverged


def test_exit_reasons_name_why_a_flight_ended(stable_gains):
    assert simulate(stable_gains, "step", duration=2.0).exit_reason is ExitReason.COMPLETED
    assert simulate(np.full(18, np.nan), "step", duration=1.0).exit_reason is ExitReason.NON_FINITE
    assert simulate(np.full(18, 1e6), "step", duration=1.0).exit_reason is ExitReason.TILT
    far = simulate(np.zeros(18), Step(target=(25.0, 0.0, 0.0)), duration=1.0)
    assert far.exit_reason is ExitReason.TOO_FAR and far.diverged


def test_threading_rule_and_identical_results_on_any_thread_count(stable_gains):
    assert threads_for(1) == 1 and threads_for(PARALLEL_MIN_BATCH - 1) == 1
    rng = np.random.default_rng(0)
    gains = stable_gains * rng.uniform(0.3, 3.0, (80, 18))
    setup = prepare("step", duration=2.0)
    full, _, _ = run_batch(setup, gains, alpha=10.0)
    limit = np.full(80, np.median(full[:, OUT_COST]))
    pruning = Pruning(limit, np.zeros(80), DIVERGENCE_PENALTY, 1)
    one, _, _ = run_batch(setup, gains, alpha=10.0, pruning=pruning, threads=1)
    two, _, _ = run_batch(setup, gains, alpha=10.0, pruning=pruning, threads=2)
    np.testing.assert_array_equal(one, two)
    assert (one[:, OUT_EXIT] == ExitReason.PRUNED).any()


def test_large_batches_share_the_cores_only_while_they_have_room(monkeypatch):
    import numba

    from quadtune.sim import core

    monkeypatch.setattr(core.os, "getloadavg", lambda: (99.0, 99.0, 99.0))
    assert threads_for(4 * PARALLEL_MIN_BATCH) == 1
    monkeypatch.setattr(core.os, "getloadavg", lambda: (0.0, 0.0, 0.0))
    assert threads_for(4 * PARALLEL_MIN_BATCH) == numba.get_num_threads()


def test_pruning_needs_a_non_negative_alpha(stable_gains):
    objective = Objective("step", alpha=-1.0, duration=1.0)
    evaluated = objective.evaluate(stable_gains[None], np.array([-math.inf]))
    assert not evaluated.pruned.any()


def test_the_kernels_inlined_eq6_is_plain_ieee_too(stable_gains):
    """LLVM inlines eq6_cost into the flight loop after linking; its operations keep their strict
    flags there, so the cost the kernel reports (and prunes on) is Python's float arithmetic on the
    kernel's accumulators — for completed, diverged and pruned flights alike."""
    setup = prepare("step", duration=3.0)
    gains = stable_gains * np.random.default_rng(5).uniform(0.3, 3.0, (96, 18))
    full, _, _ = run_batch(setup, gains, alpha=7.3, threads=1)
    limit = np.full(96, np.median(full[:, OUT_COST]))
    pruning = Pruning(limit, np.zeros(96), DIVERGENCE_PENALTY, 1)
    cut, _, _ = run_batch(setup, gains, alpha=7.3, threads=1, pruning=pruning)
    assert (cut[:, OUT_EXIT] == ExitReason.PRUNED).any() and (full[:, OUT_EXIT] == ExitReason.COMPLETED).any()
    for out in (full, cut):
        for row in out:
            assert row[OUT_COST] == (row[0] + row[1]) + row[2] + 7.3 * ((row[3] + row[4]) + row[5])
