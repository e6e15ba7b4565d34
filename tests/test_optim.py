"""The optimizers on standard functions; determinism; exact resume from a captured state."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from quadtune import optim
from quadtune.optim import OPTIMIZERS, get_optimizer
from quadtune.optim.fpa import levy_steps, mantegna_sigma


def sphere(x, centre=0.0):
    return np.sum((x - centre) ** 2, axis=1)


def rosenbrock(x):
    return np.sum(100 * (x[:, 1:] - x[:, :-1] ** 2) ** 2 + (1 - x[:, :-1]) ** 2, axis=1)


LB, UB = -5 * np.ones(4), 5 * np.ones(4)


@pytest.mark.parametrize("name", ["fpa", "pso", "cmaes", "de"])
def test_sphere_and_rosenbrock(name):
    run = {"fpa": optim.fpa, "pso": optim.pso, "cmaes": optim.cmaes, "de": optim.de}[name]
    r = run(sphere, LB, UB, population=40, iterations=150, seed=1)
    assert r.fun < 1e-4
    assert r.nfev == 40 * 150 and len(r.history) == 150
    assert all(a >= b for a, b in zip(r.history, r.history[1:]))  # best-so-far never worsens
    r = run(rosenbrock, -2 * np.ones(3), 2 * np.ones(3), population=40, iterations=300, seed=1)
    assert r.fun < 0.05


@pytest.mark.parametrize("name", ["fpa", "pso", "cmaes", "de"])
def test_optimum_on_the_lower_bound(name):
    """Clipping must let the optimizers sit exactly on a bound."""
    lb, ub = np.zeros(5), 3 * np.ones(5)
    r = optim.run_optimizer(get_optimizer(name, lb, ub, 40, 120, seed=2), lambda x: sphere(x, -1.0))
    assert r.fun - 5.0 < 1e-3  # optimum value is 5·1² at x = 0
    np.testing.assert_allclose(r.x, 0.0, atol=1e-3)
    assert np.all(r.x >= 0) and np.all(r.x <= 3)


@pytest.mark.parametrize("name", sorted(OPTIMIZERS))
def test_same_seed_same_result(name):
    a = optim.run_optimizer(get_optimizer(name, LB, UB, 20, 15, seed=7), rosenbrock)
    b = optim.run_optimizer(get_optimizer(name, LB, UB, 20, 15, seed=7), rosenbrock)
    c = optim.run_optimizer(get_optimizer(name, LB, UB, 20, 15, seed=8), rosenbrock)
    np.testing.assert_array_equal(a.x, b.x)
    assert a.history == b.history
    assert a.history != c.history


@pytest.mark.parametrize("name", sorted(OPTIMIZERS))
@pytest.mark.parametrize("stop_at", [1, 6])
def test_resume_equals_uninterrupted(name, stop_at):
    full = get_optimizer(name, LB, UB, 20, 12, seed=3)
    ref = optim.run_optimizer(full, rosenbrock)
    first = get_optimizer(name, LB, UB, 20, 12, seed=3)
    for _ in range(stop_at):
        x = first.ask()
        first.tell(x, rosenbrock(x))
    state = json.loads(json.dumps(first.state_dict()))  # through JSON, as a checkpoint is stored
    second = get_optimizer(name, LB, UB, 20, 12, seed=3)
    second.load_state_dict(state)
    res = optim.run_optimizer(second, rosenbrock)
    np.testing.assert_array_equal(res.x, ref.x)
    assert res.history == ref.history and res.mean_history == ref.mean_history and res.nfev == ref.nfev


def test_nonfinite_costs_are_treated_as_worst():
    def nasty(x):
        f = sphere(x)
        f[::3] = np.nan
        return f

    r = optim.pso(nasty, LB, UB, population=12, iterations=20, seed=0)
    assert math.isfinite(r.fun)


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="unknown algorithm"):
        get_optimizer("ga", LB, UB)
    with pytest.raises(ValueError, match="no hyper-parameter"):
        get_optimizer("pso", LB, UB, gamma=1.0)
    with pytest.raises(ValueError, match="lower bound"):
        get_optimizer("fpa", UB, LB)
    with pytest.raises(ValueError, match="checkpoint is for"):
        get_optimizer("fpa", LB, UB).load_state_dict(get_optimizer("pso", LB, UB).state_dict())


def test_table2_defaults():
    assert OPTIMIZERS["fpa"].defaults["p"] == 0.8 and OPTIMIZERS["fpa"].defaults["lam"] == 1.5
    assert (OPTIMIZERS["pso"].defaults["w"], OPTIMIZERS["pso"].defaults["c1"], OPTIMIZERS["pso"].defaults["c2"]) == (
        0.7, 1.7, 1.5,
    )


def test_mantegna_levy_steps():
    assert mantegna_sigma(1.5) == pytest.approx(0.696575, rel=1e-5)
    steps = levy_steps(np.random.default_rng(0), (200_000,), 1.5)
    assert abs(np.median(steps)) < 0.02  # symmetric
    assert np.mean(np.abs(steps) > 10) > 1e-3  # heavy tails: far more mass out there than a Gaussian's


def test_pso_velocity_clamp_and_bounds():
    opt = get_optimizer("pso", LB, UB, 30, 10, seed=0)
    for _ in range(10):
        x = opt.ask()
        assert np.all(x >= LB) and np.all(x <= UB)
        assert np.all(np.abs(opt.v) <= 0.2 * (UB - LB) + 1e-12)
        opt.tell(x, rosenbrock(x))


def rotated_ellipsoid(dim: int = 18, log10_axis_ratio: float = 1.5):
    """A non-separable quadratic: axes scaled 1 … 10^1.5 (conditioning 10^3), rotated at random
    (fixed seed), optimum off-centre. Coordinate-wise movers (PSO) struggle; CMA-ES learns the metric."""
    rng = np.random.default_rng(0)
    q, _ = np.linalg.qr(rng.standard_normal((dim, dim)))
    scales = 10.0 ** (np.arange(dim) / (dim - 1) * log10_axis_ratio)
    centre = rng.uniform(-2, 2, dim)
    return lambda x: np.sum((scales * ((x - centre) @ q.T)) ** 2, axis=1)


@pytest.mark.parametrize("seed", [0, 1])
def test_cmaes_beats_pso_on_a_rotated_ellipsoid(seed):
    """At equal evaluations (5,000), each at a sensible population: CMA-ES needs generations
    (20 × 250); PSO is given both its wide (50 × 100) and the same narrow shape."""
    f = rotated_ellipsoid()
    lb, ub = -5 * np.ones(18), 5 * np.ones(18)
    cma_best = optim.cmaes(f, lb, ub, population=20, iterations=250, seed=seed)
    pso_wide = optim.pso(f, lb, ub, population=50, iterations=100, seed=seed)
    pso_narrow = optim.pso(f, lb, ub, population=20, iterations=250, seed=seed)
    assert cma_best.nfev == pso_wide.nfev == pso_narrow.nfev == 5000
    assert cma_best.fun * 10 < min(pso_wide.fun, pso_narrow.fun)


def test_cmaes_uses_its_own_generator():
    """pycma samples from numpy's global state unless given a generator: ours must neither read
    nor move it, and two runs interleaved in one process must equal the same runs one after another."""
    np.random.seed(0)
    before = np.random.get_state()[1].copy()
    alone = [optim.run_optimizer(get_optimizer("cmaes", LB, UB, 10, 8, seed=s), rosenbrock) for s in (4, 5)]
    np.testing.assert_array_equal(np.random.get_state()[1], before)
    a, b = get_optimizer("cmaes", LB, UB, 10, 8, seed=4), get_optimizer("cmaes", LB, UB, 10, 8, seed=5)
    for _ in range(8):
        np.random.seed(np.random.randint(1000))  # whatever else moves the global state in between
        for opt in (a, b):
            x = opt.ask()
            assert np.all(x >= LB) and np.all(x <= UB)
            opt.tell(x, rosenbrock(x))
    assert a.best_history == alone[0].history and b.best_history == alone[1].history


def test_cmaes_state_is_json_and_refuses_a_bad_sigma():
    opt = get_optimizer("cmaes", LB, UB, 10, 3, seed=0)
    x = opt.ask()
    opt.tell(x, sphere(x))
    state = json.loads(json.dumps(opt.state_dict()))
    assert isinstance(state["cma"], str)  # base64 of the pickled pycma object
    with pytest.raises(ValueError, match="sigma0"):
        get_optimizer("cmaes", LB, UB, sigma0=2.0)
