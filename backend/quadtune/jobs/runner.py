"""Run one job (in a worker process): ``quadtune.tune`` with progress rows and checkpoints sent back
as messages, then the best gains evaluated on the paper's scenarios with and without wind.

The runner never touches the database: it only emits the frozen dataclasses of
``quadtune.jobs.messages`` (``Progress``, ``Checkpoint``, then one of ``Done``, ``Stopped`` — after
a cancel/shutdown request, the last checkpoint sent first — or ``Failed``), so it can run in a
local process, or on a Dask worker, unchanged.
"""

from __future__ import annotations

import json
import time
import traceback
from collections.abc import Callable

from quadtune.analysis import stability
from quadtune.errors import public_error
from quadtune.evaluation import DEFAULT_WIND_SEED, evaluate_gains
from quadtune.jobs.config import job_vehicle, tune_kwargs
from quadtune.jobs.messages import Checkpoint, Done, Failed, Progress, RunnerMessage, Stopped, StopReason
from quadtune.scenarios import PAPER_SCENARIOS
from quadtune.tuning import IterationInfo, tune


def run_job(
    job_id: int,
    config: dict,
    state: dict | None,
    emit: Callable[[RunnerMessage], None],
    stop_requested: Callable[[], int],  # a StopReason value; NONE (0) to go on
    checkpoint_every_s: float = 2.0,
    evaluate=None,
) -> None:
    """Run (or resume from ``state``) one job to its end, a stop request, or an error.

    ``evaluate``: see ``quadtune.tune`` (the Dask executor splits heavy populations with it)."""
    last_ckpt = time.monotonic()

    def checkpoint(info: IterationInfo) -> None:
        emit(Checkpoint(job_id, info.iteration + 1, json.dumps(info.optimizer.state_dict())))

    def callback(info: IterationInfo) -> bool:
        nonlocal last_ckpt
        emit(Progress(job_id, int(info.iteration), float(info.best_cost), float(info.mean_cost),
                      int(info.evaluations), float(info.elapsed_s)))
        reason = stop_requested()
        now = time.monotonic()
        if reason or now - last_ckpt >= checkpoint_every_s:
            checkpoint(info)
            last_ckpt = now
        return bool(reason)

    try:
        result = tune(**tune_kwargs(config), callback=callback, state=state, evaluate=evaluate)
        done_iterations = len(result.best_history)
        if done_iterations < config["iterations"]:
            shutdown = stop_requested() == StopReason.SHUTDOWN
            emit(Stopped(job_id, StopReason.SHUTDOWN if shutdown else StopReason.CANCEL))
            return
        evals, trajs = evaluate_result(result.gains, config)
        emit(Done(job_id, {
            "gains": [float(g) for g in result.gains], "cost": float(result.cost),
            "evaluations": int(result.evaluations), "elapsed_s": float(result.elapsed_s),
            "steps_simulated": int(result.steps_simulated),
            "stability": stability(result.gains, params=job_vehicle(config), dt=config.get("dt", 0.01)).to_dict(),
        }, evals, trajs))
    except Exception as exc:  # a job's failure must never take the worker down
        emit(Failed(job_id, public_error(exc), traceback.format_exc(limit=8)))


def evaluate_result(gains, config: dict) -> tuple[list[dict], list[tuple[str, bool, bytes]]]:
    """The config's evaluation scenarios (default: the paper's three) × wind off/on: metric rows and
    trajectory blobs."""
    rows, trajs = [], []
    scenarios = config.get("eval_scenarios") or PAPER_SCENARIOS
    for e in evaluate_gains(gains, scenarios, (None, config.get("eval_wind_seed", DEFAULT_WIND_SEED)),
                            params=job_vehicle(config)):
        rows.append({"scenario": e.scenario, "wind": e.wind, "wind_seed": e.wind_seed, "diverged": bool(e.diverged),
                     "exit_reason": e.result.exit_reason.label, **e.metrics})
        trajs.append((e.scenario, e.wind, e.trajectory.to_bytes()))
    return rows, trajs
