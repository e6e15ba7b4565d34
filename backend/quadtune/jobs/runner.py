"""Run one job (in a worker process): ``quadtune.tune`` with progress rows and checkpoints sent back
as messages, then the best gains evaluated on the paper's scenarios with and without wind.

The runner never touches the database: it only emits messages (plain tuples of picklable values),
so it can run in a local process, or on a Dask worker, unchanged.

Messages (``emit(msg)``):
- ``("progress", job_id, row)``: row = {iteration (0-based), best_cost, mean_cost, evaluations, elapsed_s}
- ``("checkpoint", job_id, iteration, state_json)``: iteration = completed iterations in the state
- ``("done", job_id, result, evaluations, trajectories)``: trajectories = [(scenario, wind, bytes)]
- ``("stopped", job_id, reason)`` after a cancel/shutdown request (the last checkpoint is sent first)
- ``("failed", job_id, error_text)``
"""

from __future__ import annotations

import json
import time
import traceback
from collections.abc import Callable

from quadtune.evaluation import DEFAULT_WIND_SEED, evaluate_gains
from quadtune.jobs.config import tune_kwargs
from quadtune.scenarios import PAPER_SCENARIOS
from quadtune.tuning import IterationInfo, tune

STOP_NONE, STOP_CANCEL, STOP_SHUTDOWN = 0, 1, 2
STOP_REASONS = {STOP_CANCEL: "cancel", STOP_SHUTDOWN: "shutdown"}


def run_job(
    job_id: int,
    config: dict,
    state: dict | None,
    emit: Callable[[tuple], None],
    stop_requested: Callable[[], int],
    checkpoint_every_s: float = 2.0,
) -> None:
    """Run (or resume from ``state``) one job to its end, a stop request, or an error."""
    last_ckpt = time.monotonic()

    def checkpoint(info: IterationInfo) -> None:
        emit(("checkpoint", job_id, info.iteration + 1, json.dumps(info.optimizer.state_dict())))

    def callback(info: IterationInfo) -> bool:
        nonlocal last_ckpt
        emit(("progress", job_id, {
            "iteration": info.iteration, "best_cost": float(info.best_cost), "mean_cost": float(info.mean_cost),
            "evaluations": int(info.evaluations), "elapsed_s": float(info.elapsed_s),
        }))
        reason = stop_requested()
        now = time.monotonic()
        if reason or now - last_ckpt >= checkpoint_every_s:
            checkpoint(info)
            last_ckpt = now
        return bool(reason)

    try:
        result = tune(**tune_kwargs(config), callback=callback, state=state)
        done_iterations = len(result.best_history)
        if done_iterations < config["iterations"]:
            emit(("stopped", job_id, STOP_REASONS.get(stop_requested(), "cancel")))
            return
        evals, trajs = evaluate_result(result.gains, config)
        emit(("done", job_id, {
            "gains": [float(g) for g in result.gains], "cost": float(result.cost),
            "evaluations": int(result.evaluations), "elapsed_s": float(result.elapsed_s),
        }, evals, trajs))
    except Exception as exc:  # noqa: BLE001 - a job's failure must never take the worker down
        emit(("failed", job_id, f"{type(exc).__name__}: {exc}\n{traceback.format_exc(limit=8)}"))


def evaluate_result(gains, config: dict) -> tuple[list[dict], list[tuple[str, bool, bytes]]]:
    """The config's evaluation scenarios (default: the paper's three) × wind off/on: metric rows and
    trajectory blobs."""
    rows, trajs = [], []
    scenarios = config.get("eval_scenarios") or PAPER_SCENARIOS
    for e in evaluate_gains(gains, scenarios, (None, config.get("eval_wind_seed", DEFAULT_WIND_SEED))):
        rows.append({"scenario": e.scenario, "wind": e.wind, "wind_seed": e.wind_seed, "diverged": bool(e.diverged),
                     **e.metrics})
        trajs.append((e.scenario, e.wind, e.trajectory.to_bytes()))
    return rows, trajs
