"""Evaluate a gain vector on scenarios × wind settings: the metrics rows and the flights behind
them. Used by the service (after each job), the paper protocol and the CLI."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from quadtune.defaults import DT, WIND_SEED
from quadtune.metrics import (
    RISE_LEVELS,
    control_effort,
    crossing_time,
    mean_from,
    overshoot_from_max,
    rmse_from,
    settling_from_last,
    step_metrics,
    tracking_metrics,
)
from quadtune.model.params import QuadParams
from quadtune.names import AXIS_NAMES, METRIC_FIELDS
from quadtune.scenarios import PAPER_SCENARIOS, Scenario, get_scenario
from quadtune.sim import metrics_kernel as mk
from quadtune.sim.core import SimResult, SimSetup, simulate
from quadtune.sim.exits import ExitReason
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


def accumulated_metrics(setup: SimSetup, out: np.ndarray) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """``flat_metrics`` of each flight of a ``metrics_kernel.run_metrics_batch`` batch, finished
    from its accumulators ``out`` (n, N_METRIC_OUT) with the same ``quadtune.metrics`` helpers:
    (metrics[name] (n,), NaN where undefined or the flight diverged; diverged (n,) bool). The step
    figures are bit-identical to ``flat_metrics`` of the recorded flight, the integrals equal to a
    few ulps (the order of summation differs; docs/engine.md, "Monte Carlo robustness")."""
    n = len(out)
    metrics = {name: np.full(n, np.nan) for name in METRIC_FIELDS}
    diverged = np.array([ExitReason(int(code)).diverged for code in out[:, mk.M_EXIT]], dtype=bool)
    t = setup.t
    duration = t[-1]
    final = setup.reference[-1]
    for i in np.flatnonzero(~diverged):
        row = out[i]
        e2, e1, te1, effort = (row[c] + row[c + 1] for c in (mk.M_E2, mk.M_E1, mk.M_TE1, mk.M_EFFORT))
        values: dict[str, float] = {
            "rmse": rmse_from(e2, duration), "mae": mean_from(e1, duration), "iae": float(e1), "itae": float(te1),
            "control_effort": float(effort * setup.dt),
        }
        if setup.scenario.kind == "step":
            for a, axis in enumerate(AXIS_NAMES):
                size = float(final[a]) - 0.0  # y0 = 0: the zero initial state
                if size == 0.0:
                    continue
                c = mk.M_AXIS + mk.N_AXIS * a
                rise = []
                for j, level in enumerate(RISE_LEVELS):
                    first, f0, f1 = row[c + mk.A_RISE + 3 * j: c + mk.A_RISE + 3 * j + 3]
                    k = int(first)
                    rise.append(math.nan if k < 0 else float(t[0]) if k == 0 else
                                crossing_time(t[k - 1], t[k], f0, f1, level))
                values[f"overshoot_pct_{axis}"] = overshoot_from_max(row[c + mk.A_OS])
                values[f"settling_time_s_{axis}"] = settling_from_last(t, int(row[c + mk.A_LAST_2]))
                values[f"settling_time_5pct_s_{axis}"] = settling_from_last(t, int(row[c + mk.A_LAST_5]))
                values[f"rise_time_s_{axis}"] = rise[1] - rise[0]
                values[f"steady_state_error_{axis}"] = float(abs(float(final[a]) - row[c + mk.A_Y]))
        for name, v in values.items():
            metrics[name][i] = v if math.isfinite(v) else math.nan
    return metrics, diverged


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
