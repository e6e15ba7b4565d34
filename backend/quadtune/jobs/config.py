"""A job's configuration: normalised once at submission, stored whole with the job, and turned
into ``quadtune.tune`` arguments by the runner — so a stored config replays the exact run."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from quadtune import defaults, rules
from quadtune.control import LOWER_BOUNDS, UPPER_BOUNDS
from quadtune.errors import ConfigError
from quadtune.model.params import QuadParams
from quadtune.optim import OPTIMIZERS
from quadtune.scenarios import PAPER_SCENARIOS, get_scenario

# Budget limits (docs/api.md): one request cannot occupy the machine for days.
POPULATION_MIN, POPULATION_MAX = rules.POPULATION_MIN, 1000
ITERATIONS_MIN, ITERATIONS_MAX = rules.ITERATIONS_MIN, 2000
BUDGET_MAX = 600_000  # population × iterations: ten paper-scale runs, about 4 minutes on 2 cores
# What a job really costs: simulated flight-seconds, population × iterations × Σ scenario durations
# × wind settings (the kernel's dt is fixed, so steps are this × 100). The default equals BUDGET_MAX
# on the paper's 10 s step; a 120 s waypoint course or robust tuning over 10 winds gets less.
FLIGHT_SECONDS_MAX = 6_000_000.0
SEEDS_MAX = rules.SEEDS_MAX
WIND_SEEDS_MAX = 10
BATCH_JOBS_MAX = 500
DEFAULTS: dict[str, Any] = {
    "algorithm": defaults.ALGORITHM, "scenario": defaults.SCENARIO, "population": defaults.POPULATION,
    "iterations": defaults.ITERATIONS, "seed": defaults.SEED, "alpha": defaults.ALPHA, "wind_seeds": [],
    "require_stable": defaults.REQUIRE_STABLE}
# The paper's per-scenario protocol (docs/paper.md): each algorithm × seed tuned on each scenario
# separately. The robust row (step under wind seeds) needs other wind seeds: a second experiment. A
# reproduction tunes the paper's own objective, plain eq. 6 (docs/engine.md, "Stability-aware tuning").
PAPER_PRESET = {"algorithms": ["fpa", "pso", "cmaes"], "scenarios": ["step", "circle", "lemniscate"],
                "population": defaults.POPULATION, "iterations": defaults.ITERATIONS,
                "seeds": list(range(defaults.PAPER_SEEDS)), "require_stable": False}


def unseen_wind_seed(wind_seeds: Sequence[int]) -> int:
    """The evaluation wind of a job tuned under ``wind_seeds``: the library's default realisation
    (``defaults.WIND_SEED``), or where tuning used it the next seed above it that tuning did not
    use. A robust job evaluated under a wind it was tuned on would measure its fit to that wind,
    not its robustness (the paper protocol's rule, docs/paper.md)."""
    used = set(wind_seeds)
    seed = defaults.WIND_SEED
    while seed in used:
        seed += 1
    return seed


def normalize_config(
    algorithm: str,
    scenarios: Sequence[str | dict],
    population: int,
    iterations: int,
    seed: int,
    *,
    wind_seeds: Sequence[int] = (),
    alpha: float = defaults.ALPHA,
    duration: float | None = None,
    hyper: dict | None = None,
    lower: Sequence[float] | None = None,
    upper: Sequence[float] | None = None,
    eval_scenarios: Sequence[str | dict] = PAPER_SCENARIOS,
    eval_wind_seed: int | None = None,
    vehicle: dict | QuadParams | None = None,
    require_stable: bool = defaults.REQUIRE_STABLE,
    min_gain_margin_db: float | None = None,
    min_phase_margin_deg: float | None = None,
) -> dict:
    """The full, explicit JSON config of one job (defaults filled in, scenarios as specs).

    After tuning, the runner flies the gains on ``eval_scenarios`` without and with wind
    ``eval_wind_seed`` — never one of ``wind_seeds`` (a ``ConfigError``); default
    ``unseen_wind_seed(wind_seeds)``: seed 0 unless tuning used it."""
    if algorithm not in OPTIMIZERS:
        raise ConfigError(f"unknown algorithm {algorithm!r}")
    hyper_defaults = OPTIMIZERS[algorithm].defaults
    full_hyper = {**hyper_defaults, **{k: float(v) for k, v in (hyper or {}).items()}}
    wind = [int(w) for w in wind_seeds]
    if eval_wind_seed is not None and int(eval_wind_seed) in wind:
        raise ConfigError(f"eval_wind_seed {int(eval_wind_seed)} is one of the tuning wind_seeds {wind}: a job "
                          "is evaluated under a wind it was not tuned on")
    return {
        "algorithm": algorithm,
        "scenarios": [get_scenario(s).to_dict() for s in scenarios],
        "population": int(population),
        "iterations": int(iterations),
        "seed": int(seed),
        "wind_seeds": wind,
        "alpha": float(alpha),
        "duration": None if duration is None else float(duration),
        "hyper": full_hyper,
        "lower": [float(v) for v in (LOWER_BOUNDS if lower is None else lower)],
        "upper": [float(v) for v in (UPPER_BOUNDS if upper is None else upper)],
        "eval_scenarios": [get_scenario(s).to_dict() for s in eval_scenarios],
        "eval_wind_seed": int(eval_wind_seed) if eval_wind_seed is not None else unseen_wind_seed(wind),
        "vehicle": (vehicle if isinstance(vehicle, QuadParams) else QuadParams.from_dict(vehicle)).to_dict(),
        "require_stable": bool(require_stable),
        "min_gain_margin_db": None if min_gain_margin_db is None else float(min_gain_margin_db),
        "min_phase_margin_deg": None if min_phase_margin_deg is None else float(min_phase_margin_deg),
    }


def job_vehicle(config: dict) -> QuadParams:
    """The vehicle a stored config flies (``normalize_config``'s ``vehicle``: the ``QuadParams``
    fields, model choices included), or the paper model for a config stored before jobs had one
    (Alembic revision 0009 fills it in)."""
    return QuadParams.from_dict(config.get("vehicle"))


def tune_kwargs(config: dict) -> dict:
    """Keyword arguments of ``quadtune.tune`` for a stored config (the one definition of a run)."""
    return {
        "algorithm": config["algorithm"],
        "scenario": list(config["scenarios"]),
        "population": config["population"],
        "iterations": config["iterations"],
        "seed": config["seed"],
        "wind": list(config["wind_seeds"]) or None,
        "alpha": config["alpha"],
        "duration": config["duration"],
        "lower": config["lower"],
        "upper": config["upper"],
        "hyper": config["hyper"],
        "params": job_vehicle(config),
        **stability_kwargs(config),
    }


def stability_kwargs(config: dict) -> dict:
    """The stability-aware tuning settings of a stored config (or an objective spec). A config
    stored before the option existed has none and ran the paper's plain eq. 6: it replays so."""
    return {"require_stable": bool(config.get("require_stable", False)),
            "min_gain_margin_db": config.get("min_gain_margin_db"),
            "min_phase_margin_deg": config.get("min_phase_margin_deg")}


def flight_seconds(config: dict) -> float:
    """Simulated flight-seconds of a stored config's tuning run (the post-run evaluation's six
    flights of one candidate are negligible beside it)."""
    per_candidate = sum(config["duration"] if config["duration"] is not None else get_scenario(s).default_duration
                        for s in config["scenarios"])
    winds = max(1, len(config["wind_seeds"]))
    return float(config["population"] * config["iterations"] * winds * per_candidate)


class BudgetExceeded(ValueError):
    """A job whose simulated flight-seconds exceed the service's cap (the API answers 422 on ``iterations``)."""


def check_flight_budget(config: dict, cap: float = FLIGHT_SECONDS_MAX) -> None:
    cost = flight_seconds(config)
    if cost > cap:
        raise BudgetExceeded(
            f"the job would simulate {cost:,.0f} flight-seconds (population × iterations × scenario durations "
            f"× wind settings); the limit is {cap:,.0f}")

