"""The protocol's configuration: what to tune, how often, and what to evaluate.

One frozen dataclass, loadable from an ``experiments/*.json`` file and overridable from the command
line, recorded in full in every report so that a report says exactly how it was made.
"""

from __future__ import annotations

import os
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path

from quadtune.errors import ConfigError
from quadtune.jsonfile import read_json_file
from quadtune.optim import OPTIMIZERS
from quadtune.scenarios import PAPER_SCENARIOS, get_scenario
from quadtune.tuning import DEFAULT_ALPHA

EXPERIMENTS_DIR = Path(__file__).resolve().parents[3] / "experiments"


@dataclass(frozen=True)
class ProtocolConfig:
    """Table 2's settings by default: FPA and PSO, population 200, 300 iterations, 10 seeds,
    tuned on the step objective (eq. 6), evaluated on step, circle and lemniscate without and with
    wind (seed ``wind_seed``)."""

    name: str = "paper"
    algorithms: tuple[str, ...] = ("fpa", "pso")
    seeds: tuple[int, ...] = tuple(range(10))
    population: int = 200
    iterations: int = 300
    tuning_scenario: str = "step"
    alpha: float = DEFAULT_ALPHA
    hyper: dict[str, dict[str, float]] = field(default_factory=dict)  # per algorithm overrides
    scenarios: tuple[str, ...] = PAPER_SCENARIOS
    wind_seed: int = 0
    workers: int | str = "auto"  # worker processes; "auto": see ``worker_count``
    out: str | None = None  # report folder; None → reports/<name>-<UTC time>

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
        if any(s < 0 for s in self.seeds):
            out.append("seeds must be non-negative")
        if self.population < 4:
            out.append("population must be at least 4")
        if self.iterations < 1:
            out.append("iterations must be at least 1")
        for spec in (self.tuning_scenario, *self.scenarios):
            try:
                get_scenario(spec)
            except (ValueError, TypeError) as exc:
                out.append(str(exc))
        for alg, hyper in self.hyper.items():
            cls = OPTIMIZERS.get(alg)
            if cls is None:
                out.append(f"hyper-parameters given for unknown algorithm {alg!r}")
            elif set(hyper) - set(cls.defaults):
                bad = sorted(set(hyper) - set(cls.defaults))[0]
                out.append(f"{alg} has no hyper-parameter {bad!r}; known: {', '.join(cls.defaults)}")
        if not (self.workers == "auto" or (isinstance(self.workers, int) and self.workers >= 1)):
            out.append(f"workers must be 'auto' or a positive integer, not {self.workers!r}")
        return out

    def worker_count(self) -> int:
        """``workers`` when given; "auto" → a process per core, but no more processes than jobs.

        Each process then runs its numba kernels on cores // workers threads: two processes × one
        thread beat one process × two threads when the batch kernel's chunks finish unevenly
        (measured: see experiments/README.md)."""
        if self.workers != "auto":
            return int(self.workers)
        cores = os.cpu_count() or 1
        return max(1, min(cores, len(self.algorithms) * len(self.seeds)))

    def to_dict(self) -> dict:
        d = asdict(self)
        d["algorithms"], d["seeds"], d["scenarios"] = list(self.algorithms), list(self.seeds), list(self.scenarios)
        return d

    @classmethod
    def from_dict(cls, data: dict) -> ProtocolConfig:
        known = {f.name for f in fields(cls)}
        unknown = set(data) - known - {"comment"}
        if unknown:
            raise ConfigError(f"unknown protocol setting(s): {', '.join(sorted(unknown))}")
        data = {k: v for k, v in data.items() if k in known}
        for key in ("algorithms", "seeds", "scenarios"):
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
        return replace(self, **{k: v for k, v in changes.items() if v is not None})
