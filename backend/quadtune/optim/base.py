"""The optimizer protocol: ask for a population, tell its costs — and capture or restore the full
state after any iteration.

Every optimizer runs for a fixed number of iterations; iteration 0 evaluates the initial
population, so a run costs exactly ``population × iterations`` evaluations (Table 2's
200 × 300 = 60,000 simulations).

Exact early abandoning (docs/engine.md): after ``ask``, ``reject_above()`` says per candidate the
cost above which ``tell`` would certainly discard it, so the objective may stop evaluating it
there and report any value above the threshold instead — ``tell`` then does exactly what it would
have done with the true cost. Everything an optimizer records (``best_*``, ``mean_history``, its
state) must depend only on what it keeps, never on the exact cost of a discarded trial.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from quadtune.defaults import ITERATIONS, POPULATION, SEED
from quadtune.errors import ConfigError
from quadtune.rules import bounds_errors, budget_errors, seed_errors

HYPER_ABS_MAX = 1.0e3


def validate_hyper(cls: type[Optimizer], hyper: dict[str, float]) -> None:
    """``ConfigError`` naming the first unknown, non-numeric, non-finite or out-of-range hyper-parameter
    (``hyper_ranges``), then the optimizer's own ``check_hyper`` hook on the full parameter set."""
    unknown = set(hyper) - set(cls.defaults)
    if unknown:
        raise ConfigError(
            f"{cls.name} has no hyper-parameter(s) {', '.join(sorted(unknown))}; "
            f"known: {', '.join(cls.defaults) or 'none'}"
        )
    for key, value in hyper.items():
        low, high = cls.hyper_ranges.get(key, (-HYPER_ABS_MAX, HYPER_ABS_MAX))
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
            raise ConfigError(f"{cls.name} hyper-parameter {key} must be a number", field=key)
        if not (math.isfinite(value) and low <= value <= high):
            raise ConfigError(f"{cls.name} hyper-parameter {key} must be a finite number in [{low:g}, {high:g}]",
                              field=key)
        if key in cls.step_sizes and not value > 0:
            raise ConfigError(f"{cls.name} hyper-parameter {key} scales every step: it must be above 0 "
                              f"(in (0, {high:g}]); with 0 the population never moves", field=key)
    cls.check_hyper({**cls.defaults, **{k: float(v) for k, v in hyper.items()}})


class Optimizer:
    """Base of the population optimizers. Subclasses implement ``_initial``, ``_propose`` and
    ``_accept``, and list their array state in ``state_arrays``."""

    name: ClassVar[str] = "base"
    defaults: ClassVar[dict[str, float]] = {}
    # closed [low, high] range of each hyper-parameter (one not listed: finite, within ±HYPER_ABS_MAX)
    hyper_ranges: ClassVar[dict[str, tuple[float, float]]] = {}
    # hyper-parameters that scale each move (PSO's vmax, DE's F, FPA's gamma): 0 is in no sense a
    # setting, it freezes the search, so their range is open at 0
    step_sizes: ClassVar[tuple[str, ...]] = ()
    state_arrays: ClassVar[tuple[str, ...]] = ()

    def __init__(self, lower, upper, population: int = POPULATION, iterations: int = ITERATIONS,
                 seed: int = SEED, **hyper: float):
        self.lower = np.asarray(lower, dtype=float).copy()
        self.upper = np.asarray(upper, dtype=float).copy()
        if self.lower.shape != self.upper.shape or self.lower.ndim != 1:
            raise ConfigError("lower and upper must be 1-D arrays of the same length")
        problems = (bounds_errors(self.lower.tolist(), self.upper.tolist()) + budget_errors(population, iterations)
                    + seed_errors(seed))
        if problems:
            raise ConfigError(problems[0])
        validate_hyper(type(self), hyper)
        self.params: dict[str, float] = {**self.defaults, **{k: float(v) for k, v in hyper.items()}}
        self.population = int(population)
        self.iterations = int(iterations)
        self.seed = int(seed)
        self.dim = len(self.lower)
        self.rng = np.random.default_rng(self.seed)
        self.iteration = 0
        self.nfev = 0
        self.best_x = np.full(self.dim, np.nan)
        self.best_f = np.inf
        self.best_history: list[float] = []
        self.mean_history: list[float] = []
        self.elapsed_s = 0.0
        self.steps_simulated = 0  # RK4 steps behind the evaluations so far (kept by ``tune``)
        self.rejected = 0  # candidates rejected unflown by stability-aware tuning so far (kept by ``tune``)

    @classmethod
    def check_hyper(cls, params: dict[str, float]) -> None:
        """Raise ConfigError (one line naming the parameter) for a hyper-parameter value this
        optimizer cannot run with; called at construction and by the service's request validation."""

    # -- the protocol ---------------------------------------------------------------------------
    def ask(self) -> np.ndarray:
        """The next population to evaluate, (population, dim), inside the bounds."""
        if self.iteration == 0:
            return self._initial()
        return np.clip(self._propose(), self.lower, self.upper)

    def reject_above(self) -> np.ndarray | None:
        """Per candidate of the population last asked for: a cost above which ``tell`` certainly
        discards it (changes no state, no best), or None when there is no such rule.

        The base class has none, and says so: an optimizer that ranks or weights every candidate
        of a population (CMA-ES, for example) needs each exact cost and must keep this default.
        Iteration 0 never prunes (there is nothing to compare with)."""
        return None

    def tell(self, x: np.ndarray, f: np.ndarray) -> None:
        """Costs of the population last asked for. Non-finite costs count as +inf."""
        f = np.asarray(f, dtype=float).reshape(-1)
        f = np.where(np.isfinite(f), f, np.inf)
        mean = self._accept(np.asarray(x, dtype=float), f)
        i = int(np.argmin(f))
        if f[i] < self.best_f:
            self.best_f = float(f[i])
            self.best_x = np.array(x[i], dtype=float)
        self.nfev += len(f)
        self.iteration += 1
        self.best_history.append(float(self.best_f))
        self.mean_history.append(float(mean))

    def done(self) -> bool:
        return self.iteration >= self.iterations

    def hyper(self) -> dict[str, float]:
        return dict(self.params)

    # -- to implement ---------------------------------------------------------------------------
    def _uniform(self, n: int) -> np.ndarray:
        return self.lower + self.rng.random((n, self.dim)) * (self.upper - self.lower)

    def _initial(self) -> np.ndarray:
        return self._uniform(self.population)

    def _greedy_reject_above(self) -> np.ndarray | None:
        """Greedy selection keeps a trial when f ≤ f_i of the member it would replace, so a trial
        is certainly discarded once its cost is above f_i (a tie f == f_i keeps it)."""
        return None if self.iteration == 0 else self.fx.copy()

    def _greedy_accept(self, x: np.ndarray, f: np.ndarray) -> float:
        """Keep each member's trial when it is no worse (≤), as FPA and DE do; iteration 0 adopts
        the initial population. Returns the population's mean cost."""
        if self.iteration == 0:
            self.x, self.fx = x.copy(), f.copy()
        else:
            better = f <= self.fx
            self.x[better] = x[better]
            self.fx[better] = f[better]
        return float(np.mean(self.fx))

    def _propose(self) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def _accept(self, x: np.ndarray, f: np.ndarray) -> float:  # pragma: no cover - abstract
        """Update the population with the evaluated ``x``, ``f``; return the population's mean cost."""
        raise NotImplementedError

    # -- checkpoints ----------------------------------------------------------------------------
    def state_dict(self) -> dict[str, Any]:
        """Everything needed to continue exactly: JSON-serialisable (floats round-trip exactly)."""
        return {
            "name": self.name,
            "iteration": self.iteration,
            "nfev": self.nfev,
            "best_x": self.best_x.tolist(),
            "best_f": self.best_f,
            "best_history": list(self.best_history),
            "mean_history": list(self.mean_history),
            "elapsed_s": self.elapsed_s,
            "steps_simulated": self.steps_simulated,
            "rejected": self.rejected,
            "rng": self.rng.bit_generator.state,
            "arrays": {k: _to_json(getattr(self, k, None)) for k in self.state_arrays},
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        if state.get("name") != self.name:
            raise ConfigError(f"checkpoint is for {state.get('name')!r}, not {self.name!r}")
        self.iteration = int(state["iteration"])
        self.nfev = int(state["nfev"])
        self.best_x = np.asarray(state["best_x"], dtype=float)
        self.best_f = float(state["best_f"])
        self.best_history = [float(v) for v in state["best_history"]]
        self.mean_history = [float(v) for v in state["mean_history"]]
        self.elapsed_s = float(state.get("elapsed_s", 0.0))
        self.steps_simulated = int(state.get("steps_simulated", 0))  # absent in older checkpoints
        self.rejected = int(state.get("rejected", 0))  # absent before stability-aware tuning
        self.rng.bit_generator.state = state["rng"]
        for k in self.state_arrays:
            v = state["arrays"].get(k)
            setattr(self, k, None if v is None else np.asarray(v, dtype=float))


def _to_json(a):
    return None if a is None else np.asarray(a).tolist()


@dataclass
class OptimizeResult:
    """What the functional optimizers return (scipy-like names)."""

    x: np.ndarray
    fun: float
    history: list[float]
    mean_history: list[float]
    nfev: int
    nit: int
    algorithm: str
    params: dict[str, float] = field(default_factory=dict)


def run_optimizer(opt: Optimizer, objective, callback=None) -> OptimizeResult:
    """Drive ``opt`` to the end on a vectorised ``objective`` (n, d) → (n,)."""
    while not opt.done():
        x = opt.ask()
        opt.tell(x, objective(x))
        if callback is not None and callback(opt):
            break
    return OptimizeResult(
        x=opt.best_x.copy(), fun=float(opt.best_f), history=list(opt.best_history),
        mean_history=list(opt.mean_history), nfev=opt.nfev, nit=opt.iteration,
        algorithm=opt.name, params=opt.hyper(),
    )
