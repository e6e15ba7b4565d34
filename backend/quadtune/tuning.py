"""The tuning objective (eq. 6) and ``tune``: an optimizer flying populations through the kernel."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from quadtune.control.pid import LOWER_BOUNDS, UPPER_BOUNDS
from quadtune.defaults import ALGORITHM, ALPHA, DT, ITERATIONS, POPULATION, REQUIRE_STABLE, SCENARIO, SEED
from quadtune.errors import ConfigError
from quadtune.model.params import QuadParams
from quadtune.model.wind import WindConfig
from quadtune.optim import get_optimizer
from quadtune.optim.base import Optimizer
from quadtune.rules import alpha_errors, margin_floor_errors
from quadtune.scenarios import Scenario, get_scenario
from quadtune.sim.core import Pruning, SimSetup, prepare, run_batch
from quadtune.sim.exits import ExitReason
from quadtune.sim.hover import hover_gate
from quadtune.sim.kernel import OUT_COST, OUT_EXIT, OUT_STEPS

DEFAULT_ALPHA = ALPHA  # eq. 6's overshoot weight (the name callers know; the value lives in quadtune.defaults)
# Far above any finite-flight cost; see ``flight_costs``. It is also the floor exact pruning uses:
# ``divergence_cost`` never goes below it.
DIVERGENCE_PENALTY = 1.0e6
# Stability-aware tuning: a candidate unstable at hover costs UNSTABLE_PENALTY·(2 − e^(−x)) ∈ [3e6, 6e6),
# x = Σ ln ρ over its unstable axes; one below a margin floor (stable) costs in [LOW_MARGIN_PENALTY, 3e6). Both
# rank after every flight, diverged ones included (``divergence_cost`` ≤ 2e6): see ``rejected_cost``.
UNSTABLE_PENALTY = 3.0e6
LOW_MARGIN_PENALTY = 2.5e6


def divergence_cost(steps_done: np.ndarray, n_steps: int) -> np.ndarray:
    """Finite cost of a diverged flight: the penalty grows the earlier it diverged, so that the
    optimizer still sees a slope towards longer-lived candidates. Never below DIVERGENCE_PENALTY
    (steps_done ≤ n_steps), which exact pruning relies on."""
    return DIVERGENCE_PENALTY * (2.0 - steps_done / n_steps)


def unstable_cost(excess: np.ndarray) -> np.ndarray:
    """Finite cost of a candidate rejected as unstable at hover: UNSTABLE_PENALTY·(2 − e^(−x)) for
    x = Σ ln ρ_b over its unstable hover blocks b (x, y, z, psi; ρ_b the block's spectral radius,
    ``quadtune.sim.hover.HoverGate.excess``), from 3e6 (marginal) towards 6e6 (a non-finite x costs
    6e6). Above every diverged flight's penalty (≤ 2e6): a stable candidate that diverges is nearer
    to a usable one than an unstable one. The slope leads the optimizers back to stability, in every
    unstable axis at once (the spectral radius alone would only see the worst)."""
    x = np.asarray(excess, dtype=float)
    return UNSTABLE_PENALTY * (2.0 - np.exp(-np.where(np.isnan(x), np.inf, np.maximum(x, 0.0))))


def low_margin_cost(phase_margin_deg: np.ndarray, floor_deg: float | None) -> np.ndarray:
    """Finite cost of a stable candidate below a margin floor: LOW_MARGIN_PENALTY plus up to 5e5 for
    the share of the phase-margin floor it lacks (flat LOW_MARGIN_PENALTY when only a gain-margin
    floor rejected it): in [2.5e6, 3e6), after every flight, before every unstable candidate."""
    pm = np.asarray(phase_margin_deg, dtype=float)
    if floor_deg is None or floor_deg <= 0:
        return np.full(pm.shape, LOW_MARGIN_PENALTY)
    lack = np.clip(1.0 - np.where(np.isfinite(pm), pm, floor_deg) / floor_deg, 0.0, 1.0)
    return LOW_MARGIN_PENALTY + (UNSTABLE_PENALTY - LOW_MARGIN_PENALTY) * 0.999 * lack


def flight_costs(out: np.ndarray, n_steps: int) -> np.ndarray:
    """Per flight: eq. 6 as the kernel composed it (``quadtune.sim.kernel.eq6_cost``:
    J = Σ_axes ∫ t |e_i| dt + α Σ_axes OS_i, the overshoot term added once, not integrated), or the
    divergence penalty for a diverged flight (or a non-finite cost). A pruned flight's entry is its
    partial cost; ``Objective.evaluate`` turns it into a bound."""
    cost = out[:, OUT_COST]
    code = out[:, OUT_EXIT]
    diverged = (code != ExitReason.COMPLETED) & (code != ExitReason.PRUNED)
    return np.where(diverged | ~np.isfinite(cost), divergence_cost(out[:, OUT_STEPS], n_steps), cost)


def steps_integrated(out: np.ndarray) -> int:
    """RK4 steps the kernel integrated for these flights (a diverged flight's last, rejected step
    included)."""
    diverged = (out[:, OUT_EXIT] != ExitReason.COMPLETED) & (out[:, OUT_EXIT] != ExitReason.PRUNED)
    return int(out[:, OUT_STEPS].sum() + diverged.sum())


@dataclass(frozen=True)
class PopulationCost:
    """What ``Objective.evaluate`` returns for a population."""

    cost: np.ndarray  # (n,) the objective; for a pruned candidate a lower bound above its threshold
    pruned: np.ndarray  # (n,) bool: abandoned early (never diverged, never penalised for it)
    steps: int  # RK4 steps integrated over every flight of the population
    rejected: np.ndarray  # (n,) int8: ExitReason UNSTABLE / LOW_MARGIN of a candidate rejected unflown, else 0


@dataclass
class Objective:
    """eq. 6 averaged over scenarios × wind settings (robust tuning when there is more than one).

    Calling it with a population (n, 18) returns n finite costs; ``evaluate`` also prunes.

    ``require_stable`` (default ``defaults.REQUIRE_STABLE``): candidates whose closed loop at hover
    is unstable in any axis (``quadtune.sim.hover``, the model of ``params``) are rejected before
    their flights with ``unstable_cost``; ``min_gain_margin_db`` / ``min_phase_margin_deg`` (None:
    no floor) also reject stable ones below those margins in any of the six loops
    (``low_margin_cost``). Every other candidate's cost is eq. 6 as without them, bit for bit;
    ``require_stable=False`` is the paper's plain objective (and ignores the floors)."""

    scenarios: Sequence[str | dict | Scenario] = ("step",)
    winds: Sequence[None | int | dict | WindConfig] = (None,)
    alpha: float = DEFAULT_ALPHA
    duration: float | None = None
    dt: float = DT
    params: QuadParams | dict | None = None
    require_stable: bool = REQUIRE_STABLE
    min_gain_margin_db: float | None = None
    min_phase_margin_deg: float | None = None
    setups: list[SimSetup] = field(init=False, repr=False)

    def __post_init__(self):
        if isinstance(self.scenarios, (str, dict, Scenario)):
            self.scenarios = [self.scenarios]
        if not isinstance(self.winds, (list, tuple)):
            self.winds = [self.winds]
        if not self.scenarios:
            raise ConfigError("at least one tuning scenario is needed")
        if problems := alpha_errors(self.alpha):
            raise ConfigError(problems[0])
        if not self.winds:
            self.winds = [None]
        if problems := margin_floor_errors(self.min_gain_margin_db, self.min_phase_margin_deg):
            raise ConfigError(problems[0])
        self.setups = [
            prepare(s, self.duration, self.dt, w, self.params) for s in self.scenarios for w in self.winds
        ]

    def __call__(self, population: np.ndarray) -> np.ndarray:
        return self.evaluate(population).cost

    def evaluate(self, population: np.ndarray, reject_above: np.ndarray | None = None) -> PopulationCost:
        """The objective of each candidate, abandoning early those that certainly cost more than
        ``reject_above`` (per candidate; None or +inf: fly everything).

        The objective is (((0 + J_1) + J_2) + … + J_m) / m over the m flights, summed in the order
        of ``setups``. A candidate's running sum is the ``prior`` of its next flight, which is cut
        as soon as (prior + J_partial) / m > reject_above — the very operations that give its final
        objective, which can only be larger (``Pruning``; docs/engine.md, "Exact early
        abandoning"). A pruned candidate skips its remaining flights and reports that bound as its
        cost. Needs α ≥ 0 (every term non-negative); with α < 0 nothing is pruned."""
        population = np.atleast_2d(np.asarray(population, dtype=float))
        n, m = len(population), len(self.setups)
        prune = reject_above is not None and self.alpha >= 0.0
        limit = np.broadcast_to(np.asarray(reject_above if prune else np.inf, dtype=float), (n,))
        total = np.zeros(n)
        bound = np.full(n, np.nan)
        rejected = np.zeros(n, dtype=np.int8)
        fixed = np.full(n, np.nan)  # the cost of a candidate rejected unflown
        if self.require_stable:
            gate = hover_gate(population, self.setups[0].params, self.dt, self.min_gain_margin_db,
                              self.min_phase_margin_deg)
            rejected[:] = gate.reason
            unstable = gate.reason == ExitReason.UNSTABLE
            low = gate.reason == ExitReason.LOW_MARGIN
            fixed[unstable] = unstable_cost(gate.excess[unstable])
            fixed[low] = low_margin_cost(gate.phase_margin_deg[low], self.min_phase_margin_deg)
        active = np.flatnonzero(rejected == 0)
        steps = 0
        for setup in self.setups:
            if len(active) == 0:
                break
            pruning = Pruning(limit[active], total[active], DIVERGENCE_PENALTY, m) if prune else None
            out, _, _ = run_batch(setup, population[active], alpha=self.alpha, pruning=pruning)
            steps += steps_integrated(out)
            cost = flight_costs(out, setup.n_steps)
            cut = out[:, OUT_EXIT] == ExitReason.PRUNED
            kept = active[~cut]
            total[kept] += cost[~cut]
            gone = active[cut]
            bound[gone] = (total[gone] + np.minimum(cost[cut], DIVERGENCE_PENALTY)) / m  # Pruning.bound
            active = kept
        pruned = ~np.isnan(bound)
        cost = np.where(pruned, bound, total / m)
        cost = np.where(rejected != 0, fixed, cost)
        return PopulationCost(cost, pruned, steps, rejected)

    def describe(self) -> dict:
        return {
            "scenarios": [get_scenario(s).to_dict() for s in self.scenarios],
            "winds": [None if (c := WindConfig.coerce(w)) is None else c.to_dict() for w in self.winds],
            "alpha": self.alpha,
            "duration": self.duration,
            "dt": self.dt,
            "require_stable": bool(self.require_stable),
            "min_gain_margin_db": self.min_gain_margin_db,
            "min_phase_margin_deg": self.min_phase_margin_deg,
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
    steps_simulated: int = 0  # RK4 steps integrated over the run (lower with pruning; same result)
    rejected: int = 0  # candidates rejected unflown by stability-aware tuning (unstable or below a margin floor)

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
            "steps_simulated": int(self.steps_simulated),
            "rejected": int(self.rejected),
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
    steps_simulated: int
    best_gains: np.ndarray
    rejected: int  # candidates of this iteration rejected unflown (stability-aware tuning)
    rejected_total: int  # … of the run so far
    optimizer: Optimizer  # call .state_dict() on it to checkpoint


def tune(
    algorithm: str = ALGORITHM,
    scenario: str | dict | Scenario | Sequence = SCENARIO,
    population: int = POPULATION,
    iterations: int = ITERATIONS,
    seed: int = SEED,
    *,
    wind: None | int | dict | WindConfig | Sequence = None,
    alpha: float = DEFAULT_ALPHA,
    duration: float | None = None,
    dt: float = DT,
    params: QuadParams | dict | None = None,
    lower: Sequence[float] | None = None,
    upper: Sequence[float] | None = None,
    hyper: dict | None = None,
    callback: Callable[[IterationInfo], bool | None] | None = None,
    state: dict | None = None,
    prune: bool = True,
    evaluate: Callable[[np.ndarray, np.ndarray | None], PopulationCost] | None = None,
    require_stable: bool = REQUIRE_STABLE,
    min_gain_margin_db: float | None = None,
    min_phase_margin_deg: float | None = None,
) -> TuneResult:
    """Tune the 18 gains with ``algorithm`` (``fpa``, ``pso``, ``cmaes``, ``de``, ``random``) on eq. 6.

    ``scenario`` and ``wind`` may be lists: the objective is then the mean over every
    scenario × wind pair (robust tuning). ``callback`` runs after every iteration; returning True
    stops the run early. ``state`` is an optimizer ``state_dict()`` to resume from: the resumed
    run finishes exactly as the uninterrupted one would.

    ``prune`` (default) abandons each flight as soon as it is certain that the optimizer will
    reject the candidate (``Optimizer.reject_above``; docs/engine.md, "Exact early abandoning"):
    the same ``gains``, ``cost``, ``best_history``, ``mean_history`` and checkpoints as
    ``prune=False``, which flies everything, at a fraction of ``steps_simulated``.

    ``evaluate(population, reject_above)`` replaces ``Objective.evaluate`` for each iteration's
    population, e.g. to split it over a cluster (``quadtune.jobs.dask_split``); it must return what
    the objective would (each candidate's cost depends on that candidate alone, so splitting the rows
    changes nothing).

    ``require_stable`` (default ``defaults.REQUIRE_STABLE``) rejects, unflown, every candidate
    whose closed loop at hover is unstable, and with ``min_gain_margin_db`` /
    ``min_phase_margin_deg`` every one below those floors (``Objective``; docs/engine.md,
    "Stability-aware tuning"); ``TuneResult.rejected`` counts them. ``require_stable=False`` is the
    paper's plain eq. 6, bit for bit as before the option existed.
    """
    scenarios: list[Any] = list(scenario) if isinstance(scenario, (list, tuple)) else [scenario]
    winds: list[Any] = list(wind) if isinstance(wind, (list, tuple)) else [wind]
    objective = Objective(scenarios, winds, alpha, duration, dt, params, require_stable, min_gain_margin_db,
                          min_phase_margin_deg)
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
        "prune": bool(prune),
    }
    elapsed0 = float(state.get("elapsed_s", 0.0)) if state else 0.0
    t0 = time.perf_counter()
    while not opt.done():
        x = opt.ask()
        evaluated = (evaluate or objective.evaluate)(x, opt.reject_above() if prune else None)
        opt.tell(x, evaluated.cost)
        opt.steps_simulated += evaluated.steps
        rejected_now = int(np.count_nonzero(evaluated.rejected))
        opt.rejected += rejected_now
        opt.elapsed_s = elapsed0 + time.perf_counter() - t0
        if callback is not None:
            info = IterationInfo(
                iteration=opt.iteration - 1,
                iterations=iterations,
                best_cost=opt.best_history[-1],
                mean_cost=opt.mean_history[-1],
                evaluations=opt.nfev,
                elapsed_s=opt.elapsed_s,
                steps_simulated=opt.steps_simulated,
                best_gains=opt.best_x.copy(),
                optimizer=opt,
                rejected=rejected_now,
                rejected_total=opt.rejected,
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
        steps_simulated=opt.steps_simulated,
        rejected=opt.rejected,
    )
