"""The transfer table: do tuned gains fly outside the model they were tuned in?

Per algorithm × tuning set-up × model: how many seeds' best gains survive RotorPy's full model
(``quadtune.crosscheck``, mode "full": motors, speed limits, rotor drag), and for the survivors the
RotorPy/quadtune ratios of RMSE and ITAE (docs/engine.md, "Cross-checking in RotorPy"). One home
for the grouping: the paper report (``quadtune.paper.transfer``) and the service's
``GET /api/compare/transfer`` both build their rows here. Plain Python (no numba, no rotorpy): it
reads ``CrosscheckResult.to_dict()`` summaries.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Iterable
from dataclasses import asdict, dataclass

from quadtune.comparison import JobOutcome
from quadtune.model.params import QuadParams


@dataclass(frozen=True)
class TransferEntry:
    """One seed's best gains flown in RotorPy's full model."""

    algorithm: str
    setup: str  # the tuning set-up's scenario label (``quadtune.setups.scenario_label``): "step", "step+wind"
    model: str  # the vehicle model the gains were tuned in and flown beside (``model_name``)
    seed: int
    job_id: int | None
    survived: bool  # RotorPy's flight: the whole duration without any of the kernel's exit reasons
    exit_reason: str
    rmse_ratio: float | None  # RotorPy / quadtune, when both survived
    itae_ratio: float | None

    @classmethod
    def from_summary(cls, algorithm: str, setup: str, seed: int, summary: dict,
                     job_id: int | None = None) -> TransferEntry:
        """From a cross-check's ``CrosscheckResult.to_dict()``."""
        return cls(algorithm=algorithm, setup=setup, model=model_name(summary.get("params")), seed=seed,
                   job_id=job_id, survived=bool(summary["rotorpy"]["survived"]),
                   exit_reason=str(summary["rotorpy"]["exit_reason"]),
                   rmse_ratio=summary.get("rmse_ratio"), itae_ratio=summary.get("itae_ratio"))


@dataclass(frozen=True)
class TransferRow:
    """One algorithm × tuning set-up × model over its seeds."""

    algorithm: str
    setup: str
    model: str
    seeds: int  # seeds flown in RotorPy
    survived: int  # of them, how many survived the full model
    rmse_ratio_median: float | None  # over the survivors (None: none survived)
    rmse_ratio_max: float | None
    itae_ratio_median: float | None
    itae_ratio_max: float | None
    failures: dict[str, int]  # exit reason → count among the seeds that did not survive

    @property
    def survival(self) -> float:
        return self.survived / self.seeds if self.seeds else math.nan

    def to_dict(self) -> dict:
        return {**asdict(self), "survival": self.survival}


def model_name(params: dict | None) -> str:
    """The vehicle model of a flight's ``params`` (``QuadParams.to_dict()``), e.g. "paper dynamics,
    lever reading, ideal actuators"; a flight stored without params is the paper model."""
    return QuadParams.from_dict(params).describe()


def _median(values: list[float]) -> float | None:
    return float(statistics.median(values)) if values else None


def transfer_rows(entries: Iterable[TransferEntry]) -> list[TransferRow]:
    """Group ``entries`` by (algorithm, set-up, model), in the order each group first appears."""
    groups: dict[tuple[str, str, str], list[TransferEntry]] = {}
    for e in entries:
        groups.setdefault((e.algorithm, e.setup, e.model), []).append(e)
    rows = []
    for (algorithm, setup, model), es in groups.items():
        rmse = [e.rmse_ratio for e in es if e.survived and e.rmse_ratio is not None]
        itae = [e.itae_ratio for e in es if e.survived and e.itae_ratio is not None]
        failures: dict[str, int] = {}
        for e in es:
            if not e.survived:
                failures[e.exit_reason] = failures.get(e.exit_reason, 0) + 1
        rows.append(TransferRow(algorithm=algorithm, setup=setup, model=model, seeds=len(es),
                                survived=sum(e.survived for e in es), rmse_ratio_median=_median(rmse),
                                rmse_ratio_max=max(rmse) if rmse else None, itae_ratio_median=_median(itae),
                                itae_ratio_max=max(itae) if itae else None, failures=failures))
    return rows


def flight_scenario(outcome: JobOutcome) -> str | dict:
    """The scenario a job's gains fly in the transfer table: its first tuning scenario (a name or a
    spec, from its stored config; for a tuning set-up "step+circle+wind", the step), without wind."""
    scenarios = (outcome.extra.get("config") or {}).get("scenarios") or [outcome.tuning_scenario.split("+", 1)[0]]
    return scenarios[0]
