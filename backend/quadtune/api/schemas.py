"""Request bodies with their limits (docs/api.md). Each check sits on the field it is about, so a
422 names that field in ``loc``."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationInfo, field_validator, model_validator

from quadtune.control import GAIN_NAMES
from quadtune.jobs.config import (
    BATCH_JOBS_MAX,
    BUDGET_MAX,
    DEFAULTS,
    ITERATIONS_MAX,
    ITERATIONS_MIN,
    PAPER_PRESET,
    POPULATION_MAX,
    POPULATION_MIN,
    SEEDS_MAX,
    WIND_SEEDS_MAX,
)
from quadtune.optim import OPTIMIZERS
from quadtune.scenarios import get_scenario

N = len(GAIN_NAMES)
ScenarioSpec = str | dict[str, Any]


def _check_algorithm(name: str) -> str:
    if name not in OPTIMIZERS:
        raise ValueError(f"unknown algorithm {name!r}; known: {', '.join(sorted(OPTIMIZERS))}")
    return name


def _check_scenario(spec: ScenarioSpec) -> ScenarioSpec:
    try:
        get_scenario(spec)
    except (ValueError, TypeError) as exc:
        raise ValueError(str(exc)) from None
    return spec


def _check_hyper(algorithm: str | None, hyper: dict[str, float]) -> None:
    if algorithm is None:
        return
    unknown = set(hyper) - set(OPTIMIZERS[algorithm].defaults)
    if unknown:
        known = ", ".join(OPTIMIZERS[algorithm].defaults) or "none"
        raise ValueError(f"{algorithm} has no hyper-parameter(s) {', '.join(sorted(unknown))}; known: {known}")
    OPTIMIZERS[algorithm].check_hyper({**OPTIMIZERS[algorithm].defaults, **hyper})


def _check_bounds(lower: list[float] | None, upper: list[float] | None) -> None:
    from quadtune.control import LOWER_BOUNDS, UPPER_BOUNDS

    lo = list(LOWER_BOUNDS) if lower is None else lower
    up = list(UPPER_BOUNDS) if upper is None else upper
    bad = [GAIN_NAMES[i] for i in range(N) if not lo[i] < up[i]]
    if bad:
        raise ValueError(f"every lower bound must be below its upper bound (not so for {', '.join(bad)})")


class _Budget:
    """population × iterations within BUDGET_MAX, reported on ``iterations``."""

    @field_validator("iterations")
    @classmethod
    def _budget(cls, v: int, info: ValidationInfo) -> int:
        _check_budget(info.data.get("population"), v)
        return v


class _Bounds:
    """Optional search-space bounds (18 each, Table 2 by default), checked on ``upper``."""

    @field_validator("upper")
    @classmethod
    def _bounds(cls, v: list[float] | None, info: ValidationInfo) -> list[float] | None:
        _check_bounds(info.data.get("lower"), v)
        return v


def _check_budget(population: int | None, iterations: int) -> None:
    if population is not None and population * iterations > BUDGET_MAX:
        raise ValueError(f"population × iterations = {population * iterations} exceeds the limit {BUDGET_MAX}")


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class JobCreate(_Budget, _Bounds, _Strict):
    algorithm: str = DEFAULTS["algorithm"]
    scenario: ScenarioSpec = DEFAULTS["scenario"]
    scenarios: list[ScenarioSpec] | None = Field(None, min_length=1, max_length=10)
    population: int = Field(DEFAULTS["population"], ge=POPULATION_MIN, le=POPULATION_MAX)
    iterations: int = Field(DEFAULTS["iterations"], ge=ITERATIONS_MIN, le=ITERATIONS_MAX)
    seed: int = Field(DEFAULTS["seed"], ge=0, le=2**32 - 1)
    wind_seeds: list[int] = Field(default_factory=list, max_length=WIND_SEEDS_MAX)
    alpha: float = Field(DEFAULTS["alpha"], ge=0, le=1e6)
    duration: float | None = Field(None, ge=0.5, le=120)
    hyper: dict[str, float] = Field(default_factory=dict)
    lower: list[float] | None = Field(None, min_length=N, max_length=N)
    upper: list[float] | None = Field(None, min_length=N, max_length=N)
    label: str | None = Field(None, max_length=200)
    experiment_id: int | None = None

    _alg = field_validator("algorithm")(classmethod(lambda cls, v: _check_algorithm(v)))
    _scen = field_validator("scenario")(classmethod(lambda cls, v: _check_scenario(v)))

    @field_validator("scenarios")
    @classmethod
    def _scenarios(cls, v):
        return None if v is None else [_check_scenario(s) for s in v]

    @field_validator("hyper")
    @classmethod
    def _hyper(cls, v: dict[str, float], info: ValidationInfo) -> dict[str, float]:
        _check_hyper(info.data.get("algorithm"), v)
        return v

    def tuning_scenarios(self) -> list[ScenarioSpec]:
        return list(self.scenarios) if self.scenarios else [self.scenario]


class ExperimentCreate(_Budget, _Bounds, _Strict):
    name: str = Field("experiment", min_length=1, max_length=200)
    preset: Literal["paper"] | None = None
    algorithms: list[str] = Field(default_factory=lambda: ["fpa", "pso"], min_length=1, max_length=len(OPTIMIZERS))
    seeds: list[int] = Field(default_factory=lambda: [0], min_length=1, max_length=SEEDS_MAX)
    scenarios: list[ScenarioSpec] = Field(default_factory=lambda: ["step"], min_length=1, max_length=10)
    population: int = Field(DEFAULTS["population"], ge=POPULATION_MIN, le=POPULATION_MAX)
    iterations: int = Field(DEFAULTS["iterations"], ge=ITERATIONS_MIN, le=ITERATIONS_MAX)
    wind_seeds: list[int] = Field(default_factory=list, max_length=WIND_SEEDS_MAX)
    alpha: float = Field(DEFAULTS["alpha"], ge=0, le=1e6)
    duration: float | None = Field(None, ge=0.5, le=120)
    hyper: dict[str, dict[str, float]] = Field(default_factory=dict)
    lower: list[float] | None = Field(None, min_length=N, max_length=N)
    upper: list[float] | None = Field(None, min_length=N, max_length=N)

    @model_validator(mode="before")
    @classmethod
    def _preset(cls, data):
        """``preset: paper`` fills Table 2's protocol; explicitly given fields win."""
        if isinstance(data, dict) and data.get("preset") == "paper":
            data = {**PAPER_PRESET, "name": "paper reproduction", **data}
        return data

    @field_validator("algorithms")
    @classmethod
    def _algorithms(cls, v: list[str]) -> list[str]:
        return [_check_algorithm(a) for a in v]

    @field_validator("seeds")
    @classmethod
    def _seeds(cls, v: list[int]) -> list[int]:
        if any(s < 0 or s > 2**32 - 1 for s in v):
            raise ValueError("seeds are integers in 0..2^32-1")
        if len(set(v)) != len(v):
            raise ValueError("seeds must be distinct")
        return v

    @field_validator("scenarios")
    @classmethod
    def _scenarios(cls, v: list[ScenarioSpec], info: ValidationInfo) -> list[ScenarioSpec]:
        n = len(info.data.get("algorithms") or [1]) * len(info.data.get("seeds") or [1]) * len(v)
        if n > BATCH_JOBS_MAX:
            raise ValueError(f"the batch would make {n} jobs; the limit is {BATCH_JOBS_MAX}")
        return [_check_scenario(s) for s in v]

    @field_validator("hyper")
    @classmethod
    def _hyper(cls, v: dict[str, dict[str, float]], info: ValidationInfo) -> dict[str, dict[str, float]]:
        for alg, params in v.items():
            _check_algorithm(alg)
            _check_hyper(alg, params)
        return v
