"""Evaluate a gain vector on scenarios × wind settings: the metrics rows and the flights behind
them. Used by the service (after each job), the paper protocol and the CLI."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from quadtune.defaults import DT, WIND_SEED
from quadtune.metrics import control_effort, step_metrics, tracking_metrics
from quadtune.model.params import QuadParams
from quadtune.names import METRIC_FIELDS
from quadtune.scenarios import PAPER_SCENARIOS, Scenario, get_scenario
from quadtune.sim.core import SimResult, simulate
from quadtune.sim.trajectory import Trajectory

DEFAULT_WIND_SEED = WIND_SEED  # the name callers know; the value lives in quadtune.defaults


@dataclass
class Evaluation:
    scenario: str
    wind: bool
    wind_seed: int | None
    diverged: bool
    metrics: dict[str, float | None]  # METRIC_FIELDS; None where undefined (step figures off a step)
    result: SimResult

    @property
    def trajectory(self) -> Trajectory:
        return Trajectory.from_result(self.result)


def _finite_or_none(v: float | None) -> float | None:
    return None if v is None or not math.isfinite(v) else float(v)


def flat_metrics(result: SimResult) -> dict[str, float | None]:
    """Tracking metrics for every scenario, plus per-axis step figures where it is a step."""
    row: dict[str, float | None] = {k: None for k in METRIC_FIELDS}
    row.update(tracking_metrics(result))
    row["control_effort"] = control_effort(result)
    if result.scenario.kind == "step":
        for axis, figs in step_metrics(result).items():
            for f, v in figs.items():
                row[f"{f}_{axis}"] = v
    return {k: _finite_or_none(v) for k, v in row.items()}


def evaluate_gains(
    gains,
    scenarios: Sequence[str | dict | Scenario] = PAPER_SCENARIOS,
    wind_seeds: Sequence[int | None] = (None, DEFAULT_WIND_SEED),
    params: QuadParams | dict | None = None,
    dt: float = DT,
) -> list[Evaluation]:
    """Fly ``gains`` on every scenario with each wind setting (None = no wind)."""
    out = []
    for spec in scenarios:
        scen = get_scenario(spec)
        for seed in wind_seeds:
            res = simulate(np.asarray(gains, float), scen, dt=dt, wind=seed, params=params)
            out.append(
                Evaluation(scen.name, seed is not None, seed, res.diverged, flat_metrics(res), res)
            )
    return out
