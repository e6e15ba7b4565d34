"""The tuning objective (eq. 6) and ``tune``: an optimizer flying populations through the kernel."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from quadtune.control.pid import LOWER_BOUNDS, UPPER_BOUNDS
from quadtune.errors import ConfigError
from quadtune.model.params import QuadParams
from quadtune.model.wind import WindConfig
from quadtune.optim import get_optimizer
from quadtune.optim.base import Optimizer
from quadtune.scenarios import Scenario, get_scenario
from quadtune.sim.core import SimSetup, prepare, run_batch
from quadtune.sim.kernel import OUT_DIVERGED, OUT_ITAE, OUT_OS, OUT_STEPS

DEFAULT_ALPHA = 10.0  # eq. 6's overshoot weight, per metre of overshoot (DESIGN.md)
DIVERGENCE_PENALTY = 1.0e6  # far above any finite-flight cost; see ``objective_from_kernel``


def itae_overshoot_cost(itae_axes: np.ndarray, overshoot_axes: np.ndarray, alpha: float) -> np.ndarray:
    """eq. 6 as DESIGN.md reads it: J = Σ_axes ∫ t |e_i| dt + α Σ_axes OS_i (the overshoot term
    added once, not integrated)."""
    return itae_axes.sum(axis=-1) + alpha * overshoot_axes.sum(axis=-1)


def divergence_cost(steps_done: np.ndarray, n_steps: int) -> np.ndarray:
    """Finite cost of a diverged flight: the penalty grows the earlier it diverged, so that the
    optimizer still sees a slope towards longer-lived candidates."""
    return DIVERGENCE_PENALTY * (2.0 - steps_done / n_steps)


def objective_from_kernel(out: np.ndarray, n_steps: int, alpha: float) -> np.ndarray:
    cost = itae_overshoot_cost(out[:, OUT_ITAE:OUT_ITAE + 3], out[:, OUT_OS:OUT_OS + 3], alpha)
    diverged = out[:, OUT_DIVERGED] > 0
    cost = np.where(diverged | ~np.isfinite(cost), divergence_cost(out[:, OUT_STEPS], n_steps), cost)
    return cost


@dataclass
class Objective:
    """eq. 6 averaged over scenarios × wind settings (robust tuning when there is more than one).

    Calling it with a population (n, 18) returns n finite costs."""

    scenarios: Sequence[str | dict | Scenario] = ("step",)
    winds: Sequence[None | int | dict | WindConfig] = (None,)
    alpha: float = DEFAULT_ALPHA
    duration: float | None = None
    dt: float = 0.01
    params: QuadParams | dict | None = None
    setups: list[SimSetup] = field(init=False, repr=False)

    def __post_init__(self):
        if isinstance(self.scenarios, (str, dict, Scenario)):
            self.scenarios = [self.scenarios]
        if not isinstance(self.winds, (list, tuple)):
            self.winds = [self.winds]
        if not self.scenarios:
            raise ConfigError("at least one tuning scenario is needed")
        if not self.winds:
            self.winds = [None]
        self.setups = [
            prepare(s, self.duration, self.dt, w, self.params) for s in self.scenarios for w in self.winds
        ]

    def __call__(self, population: np.ndarray) -> np.ndarray:
        total = np.zeros(len(population))
        for setup in self.setups:
            out, _, _ = run_batch(setup, population)
            total += objective_from_kernel(out, setup.n_steps, self.alpha)
        return total / len(self.setups)

    def describe(self) -> dict:
        return {
            "scenarios": [get_scenario(s).to_dict() for s in self.scenarios],
            "winds": [None if w is None else WindConfig.coerce(w).to_dict() for w in self.winds],
            "alpha": self.alpha,
            "duration": self.duration,
            "dt": self.dt,
        }


@dataclass
class TuneResult:
    """The outcome of one tuning run."""

    gains: np.ndarray
    cost: float
    best_history: list[float]
    mean_history: list[float]
    evaluations: int
    elapsed_s: float
    algorithm: str
    seed: int
    config: dict

    def to_dict(self) -> dict:
        return {
            "algorithm": self.algorithm,
            "seed": self.seed,
            "gains": [float(g) for g in self.gains],
            "cost": float(self.cost),
            "best_history": [float(v) for v in self.best_history],
            "mean_history": [float(v) for v in self.mean_history],
            "evaluations": int(self.evaluations),
            "elapsed_s": float(self.elapsed_s),
            "config": self.config,
        }


@dataclass
class IterationInfo:
    """What the per-iteration callback receives."""

    iteration: int  # 0-based
    iterations: int
    best_cost: float
    mean_cost: float
    evaluations: int
    elapsed_s: float
    best_gains: np.ndarray
    optimizer: Optimizer  # call .state_dict() on it to checkpoint


def tune(
    algorithm: str = "fpa",
    scenario: str | dict | Scenario | Sequence = "step",
    population: int = 200,
    iterations: int = 300,
    seed: int = 0,
    *,
    wind: None | int | dict | WindConfig | Sequence = None,
    alpha: float = DEFAULT_ALPHA,
    duration: float | None = None,
    dt: float = 0.01,
    params: QuadParams | dict | None = None,
    lower: Sequence[float] | None = None,
    upper: Sequence[float] | None = None,
    hyper: dict | None = None,
    callback: Callable[[IterationInfo], bool | None] | None = None,
    state: dict | None = None,
) -> TuneResult:
    """Tune the 18 gains with ``algorithm`` (``fpa``, ``pso``, ``cmaes``, ``de``, ``random``) on eq. 6.

    ``scenario`` and ``wind`` may be lists: the objective is then the mean over every
    scenario × wind pair (robust tuning). ``callback`` runs after every iteration; returning True
    stops the run early. ``state`` is an optimizer ``state_dict()`` to resume from: the resumed
    run finishes exactly as the uninterrupted one would.
    """
    scenarios = list(scenario) if isinstance(scenario, (list, tuple)) else [scenario]
    winds = list(wind) if isinstance(wind, (list, tuple)) else [wind]
    objective = Objective(scenarios, winds, alpha, duration, dt, params)
    lb = np.asarray(LOWER_BOUNDS if lower is None else lower, dtype=float)
    ub = np.asarray(UPPER_BOUNDS if upper is None else upper, dtype=float)
    opt = get_optimizer(algorithm, lb, ub, population=population, iterations=iterations, seed=seed, **(hyper or {}))
    if state is not None:
        opt.load_state_dict(state)
    config = {
        "algorithm": algorithm,
        "population": population,
        "iterations": iterations,
        "seed": seed,
        "hyper": opt.hyper(),
        "lower": lb.tolist(),
        "upper": ub.tolist(),
        "objective": objective.describe(),
    }
    elapsed0 = float(state.get("elapsed_s", 0.0)) if state else 0.0
    t0 = time.perf_counter()
    while not opt.done():
        x = opt.ask()
        f = objective(x)
        opt.tell(x, f)
        opt.elapsed_s = elapsed0 + time.perf_counter() - t0
        if callback is not None:
            info = IterationInfo(
                iteration=opt.iteration - 1,
                iterations=iterations,
                best_cost=opt.best_history[-1],
                mean_cost=opt.mean_history[-1],
                evaluations=opt.nfev,
                elapsed_s=opt.elapsed_s,
                best_gains=opt.best_x.copy(),
                optimizer=opt,
            )
            if callback(info):
                break
    return TuneResult(
        gains=opt.best_x.copy(),
        cost=float(opt.best_f),
        best_history=list(opt.best_history),
        mean_history=list(opt.mean_history),
        evaluations=opt.nfev,
        elapsed_s=elapsed0 + time.perf_counter() - t0,
        algorithm=algorithm,
        seed=seed,
        config=config,
    )
