"""The protocol's configuration: what to tune, how often, and what to evaluate.

The paper's eq. 6 integrates "over the fixed time interval T, corresponding to the duration of the
tested trajectory": each scenario is tuned on itself. So every algorithm × seed is tuned once per
``tuning_scenarios`` entry (docs/paper.md), plus the robust row (tuned on the step under several
wind realisations, evaluated under one it never saw).

One frozen dataclass, loadable from an ``experiments/*.json`` file and overridable from the command
line, recorded in full in every report so that a report says exactly how it was made.
"""

from __future__ import annotations

import os
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path
from typing import Any, ClassVar

from quadtune.defaults import (
    ITERATIONS,
    POPULATION,
    ROBUST_EVAL_WIND_SEEDS,
    ROBUST_HOLD_S,
    ROBUST_WIND_SEEDS,
    ROBUSTNESS_SAMPLES,
    WIND_SEED,
)
from quadtune.errors import ConfigError
from quadtune.jsonfile import read_json_file
from quadtune.optim import OPTIMIZERS
from quadtune.optim.base import validate_hyper
from quadtune.rules import SEED_MAX, SEEDS_MAX, WORKERS_MAX, budget_errors, seed_errors
from quadtune.scenarios import PAPER_SCENARIOS, get_scenario
from quadtune.setups import scenario_label
from quadtune.tuning import DEFAULT_ALPHA

EXPERIMENTS_DIR = Path(__file__).resolve().parents[3] / "experiments"


def _wind_seed_problems(name: str, seeds: tuple[int, ...]) -> list[str]:
    """What is wrong with a list of wind seeds called ``name`` (empty, repeated, not non-negative
    integers): the robust row's tuning winds and its evaluation winds obey the same rules."""
    out = []
    if not seeds:
        out.append(f"{name} needs at least one wind seed")
    if len(set(seeds)) != len(seeds):
        out.append(f"{name} lists a seed twice")
    if any(seed_errors(w) for w in seeds):
        out.append(f"{name} must be integers in [0, {SEED_MAX}]")
    return out


@dataclass(frozen=True)
class RobustRow:
    """The robust-under-wind row: ``algorithms`` (empty: all of the protocol's) × seeds tuned on
    ``scenario`` with the objective averaged over the wind realisations ``wind_seeds`` (eq. 6 per
    flight, ``quadtune.tuning.Objective``); evaluated, like every job, under the protocol's
    ``wind_seed``, which must not be one of them.

    The report's robust table (``quadtune.paper.robust``) flies it and the step-tuned gains under
    each of ``eval_wind_seeds`` (none a tuning seed) and counts a disturbed step as settled into a
    band only with ``hold_s`` seconds of the flight left inside it. Those two change the report
    only, not the jobs (``_experiment_key``)."""

    scenario: str = "step"
    wind_seeds: tuple[int, ...] = ROBUST_WIND_SEEDS
    algorithms: tuple[str, ...] = ()
    eval_wind_seeds: tuple[int, ...] = ROBUST_EVAL_WIND_SEEDS
    hold_s: float = ROBUST_HOLD_S

    REPORT_ONLY: ClassVar[tuple[str, ...]] = ("eval_wind_seeds", "hold_s")

    @property
    def setup(self) -> str:
        """The row's tuning set-up name (``quadtune.setups.scenario_label``), e.g. "step+wind"."""
        return scenario_label([self.scenario], self.wind_seeds)

    def problems(self, protocol_algorithms: tuple[str, ...], eval_wind_seed: int) -> list[str]:
        out = []
        out.extend(_wind_seed_problems("robust.wind_seeds", self.wind_seeds))
        if eval_wind_seed in self.wind_seeds:
            out.append(f"robust.wind_seeds must not contain the evaluation wind_seed {eval_wind_seed}: "
                       "the robust row is evaluated under wind it was not tuned on")
        out.extend(_wind_seed_problems("robust.eval_wind_seeds", self.eval_wind_seeds))
        seen = sorted(set(self.eval_wind_seeds) & set(self.wind_seeds))
        if seen:
            out.append(f"robust.eval_wind_seeds must not contain a tuning wind seed ({seen[0]}): the robust row is "
                       "compared under winds it was not tuned on")
        extra = [a for a in self.algorithms if a not in protocol_algorithms]
        if extra:
            out.append(f"robust.algorithms {extra[0]!r} is not one of the protocol's algorithms")
        try:
            duration = get_scenario(self.scenario).default_duration
        except (ValueError, TypeError) as exc:
            out.append(f"robust.scenario: {exc}")
            return out
        if isinstance(self.hold_s, bool) or not isinstance(self.hold_s, (int, float)) or not (
                0 < self.hold_s < duration):
            out.append(f"robust.hold_s must be a number of seconds in (0, {duration:g}), the flight's duration, "
                       f"not {self.hold_s!r}")
        return out

    def to_dict(self) -> dict:
        return {"scenario": self.scenario, "wind_seeds": list(self.wind_seeds), "algorithms": list(self.algorithms),
                "eval_wind_seeds": list(self.eval_wind_seeds), "hold_s": self.hold_s}

    @classmethod
    def from_dict(cls, data) -> RobustRow | None:
        if data is None:
            return None
        if not isinstance(data, dict):
            raise ConfigError("robust must be an object or null")
        unknown = set(data) - {f.name for f in fields(cls)}
        if unknown:
            raise ConfigError(f"unknown robust setting(s): {', '.join(sorted(unknown))}")
        for key in ("wind_seeds", "algorithms", "eval_wind_seeds"):
            if key in data and not isinstance(data[key], list):
                raise ConfigError(f"robust.{key} must be a list")
        fields_: dict[str, Any] = {k: tuple(v) if isinstance(v, list) else v for k, v in data.items()}
        return cls(**fields_)


TRANSFER_DURATION_MAX = 120.0  # s of RotorPy flight per tuned vector (~0.25 s of CPU per flown second)


@dataclass(frozen=True)
class ProtocolConfig:
    """Table 2's settings by default: FPA, PSO and CMA-ES, population 200, 300 iterations, 10
    seeds, each tuned on the step, the circle and the lemniscate separately (eq. 6 over the tested
    trajectory), plus the robust row; every tuned controller is evaluated on step, circle and
    lemniscate without and with wind (seed ``wind_seed``)."""

    name: str = "paper"
    algorithms: tuple[str, ...] = ("fpa", "pso", "cmaes")
    seeds: tuple[int, ...] = tuple(range(10))
    population: int = POPULATION
    iterations: int = ITERATIONS
    tuning_scenarios: tuple[str, ...] = PAPER_SCENARIOS
    robust: RobustRow | None = field(default_factory=RobustRow)
    # tuned again with stability-aware tuning (docs/engine.md), reported beside the reproduction,
    # which keeps the paper's plain eq. 6; () for none
    stable_scenarios: tuple[str, ...] = PAPER_SCENARIOS
    alpha: float = DEFAULT_ALPHA
    hyper: dict[str, dict[str, float]] = field(default_factory=dict)  # per algorithm overrides
    scenarios: tuple[str, ...] = PAPER_SCENARIOS
    wind_seed: int = WIND_SEED
    workers: int | str = "auto"  # worker processes; "auto": see ``worker_count``
    out: str | None = None  # report folder; None → reports/<name>-<UTC time>
    # vehicles of the report's Monte Carlo robustness study (±20 %, wind; 0: margins only)
    analysis_samples: int = ROBUSTNESS_SAMPLES
    # seconds each tuned vector flies in RotorPy for the transfer table (quadtune.paper.transfer):
    # None, each scenario's own duration; 0, no transfer table
    transfer_duration: float | None = None

    def __post_init__(self):
        errors = self.problems()
        if errors:
            raise ConfigError(errors[0])

    def problems(self) -> list[str]:
        """Every reason this configuration cannot run, as one-line messages."""
        out = []
        unknown = [a for a in self.algorithms if a not in OPTIMIZERS]
        if unknown:
            out.append(f"unknown algorithm {unknown[0]!r}; known: {', '.join(OPTIMIZERS)}")
        if not self.algorithms:
            out.append("at least one algorithm is needed")
        if len(set(self.algorithms)) != len(self.algorithms):
            out.append("an algorithm is listed twice")
        if not self.seeds:
            out.append("at least one seed is needed")
        if len(set(self.seeds)) != len(self.seeds):
            out.append("a seed is listed twice")
        if len(self.seeds) > SEEDS_MAX:
            out.append(f"at most {SEEDS_MAX} seeds, not {len(self.seeds)}")
        if bad := [s for s in self.seeds if seed_errors(s)]:
            out.append(f"seeds must be integers in [0, {SEED_MAX}], not {bad}")
        out.extend(seed_errors(self.wind_seed, "wind_seed"))
        out.extend(budget_errors(self.population, self.iterations))
        if not 0 <= self.analysis_samples <= 5000:
            out.append("analysis_samples must be in [0, 5000]")
        if self.transfer_duration is not None and not (
                isinstance(self.transfer_duration, (int, float)) and not isinstance(self.transfer_duration, bool)
                and 0 <= self.transfer_duration <= TRANSFER_DURATION_MAX):
            out.append(f"transfer_duration must be null or in [0, {TRANSFER_DURATION_MAX:g}] s, "
                       f"not {self.transfer_duration!r}")
        if not self.tuning_scenarios:
            out.append("at least one tuning scenario is needed")
        if len(set(self.tuning_scenarios)) != len(self.tuning_scenarios):
            out.append("a tuning scenario is listed twice")
        if len(set(self.stable_scenarios)) != len(self.stable_scenarios):
            out.append("a stable_scenarios entry is listed twice")
        for spec in (*self.tuning_scenarios, *self.stable_scenarios, *self.scenarios):
            try:
                get_scenario(spec)
            except (ValueError, TypeError) as exc:
                out.append(str(exc))
        if self.robust is not None:
            out += self.robust.problems(self.algorithms, self.wind_seed)
        for alg, hyper in self.hyper.items():
            cls = OPTIMIZERS.get(alg)
            if cls is None:
                out.append(f"hyper-parameters given for unknown algorithm {alg!r}")
            else:
                try:
                    validate_hyper(cls, hyper)
                except ConfigError as exc:
                    out.append(str(exc))
        if not (self.workers == "auto" or (isinstance(self.workers, int) and not isinstance(self.workers, bool)
                                           and 1 <= self.workers <= WORKERS_MAX)):
            out.append(f"workers must be 'auto' or an integer in [1, {WORKERS_MAX}], not {self.workers!r}")
        return out

    def worker_count(self) -> int:
        """``workers`` when given; "auto" → a process per core, but no more processes than jobs.

        Each process then runs its numba kernels on cores // workers threads: two processes × one
        thread beat one process × two threads when the batch kernel's chunks finish unevenly
        (measured: see experiments/README.md)."""
        if self.workers != "auto":
            return int(self.workers)
        cores = os.cpu_count() or 1
        return max(1, min(cores, WORKERS_MAX, self.job_count()))

    def robust_algorithms(self) -> tuple[str, ...]:
        if self.robust is None:
            return ()
        return self.robust.algorithms or self.algorithms

    def job_count(self) -> int:
        return len(self.seeds) * (len(self.algorithms) * (len(self.tuning_scenarios) + len(self.stable_scenarios))
                                  + len(self.robust_algorithms()))

    def to_dict(self) -> dict:
        d = asdict(self)
        for key in ("algorithms", "seeds", "scenarios", "tuning_scenarios", "stable_scenarios"):
            d[key] = list(getattr(self, key))
        d["robust"] = None if self.robust is None else self.robust.to_dict()
        return d

    @classmethod
    def from_dict(cls, data: dict) -> ProtocolConfig:
        known = {f.name for f in fields(cls)}
        if "tuning_scenario" in data and "tuning_scenarios" not in data:  # files written before per-scenario tuning
            data = {**data, "tuning_scenarios": [data["tuning_scenario"]]}
        data = {k: v for k, v in data.items() if k != "tuning_scenario"}
        unknown = set(data) - known - {"comment"}
        if unknown:
            raise ConfigError(f"unknown protocol setting(s): {', '.join(sorted(unknown))}")
        data = {k: v for k, v in data.items() if k in known}
        if "robust" in data:
            data["robust"] = RobustRow.from_dict(data["robust"])
        for key in ("algorithms", "seeds", "scenarios", "tuning_scenarios", "stable_scenarios"):
            if key in data:
                if key == "seeds" and isinstance(data[key], int):
                    data[key] = list(range(data[key]))
                if not isinstance(data[key], list):
                    raise ConfigError(f"{key} must be a list")
                data[key] = tuple(data[key])
        for key in ("population", "iterations", "wind_seed"):
            if key in data and (not isinstance(data[key], int) or isinstance(data[key], bool)):
                raise ConfigError(f"{key} must be an integer, not {data[key]!r}")
        return cls(**data)

    @classmethod
    def load(cls, path: str | Path) -> ProtocolConfig:
        data = read_json_file(path, "protocol file")
        if not isinstance(data, dict):
            raise ConfigError(f"protocol file {path} must hold a JSON object")
        return cls.from_dict(data)

    def with_overrides(self, **changes) -> ProtocolConfig:
        """Command-line values on top of a protocol file; ``robust=False`` drops the robust row."""
        changes = {k: v for k, v in changes.items() if v is not None}
        if changes.get("robust") is False:
            changes["robust"] = None
        return replace(self, **changes)
