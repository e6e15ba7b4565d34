"""Split one heavy job's population evaluation over a Dask cluster's workers.

A job whose objective is heavy (robust tuning over many scenarios × wind seeds: tens of flights per
candidate) spends nearly all of an iteration in ``Objective.evaluate``. Each candidate's cost
depends on that candidate's row alone (and its own pruning threshold), so the rows can be cut into
chunks, evaluated on several workers, and put back in order: the costs, the pruned flags and the
step count are exactly the unsplit ones, and so is everything the optimizer does with them.

**When it pays** (``split_chunks``): an iteration split into k chunks costs about T/k + R instead
of T, where T is the unsplit evaluation time and R the round trip of submitting k small tasks and
gathering their results (measured by ``experiments/dask_bench.py``: tens of milliseconds on
loopback; see experiments/README.md). So a job is split only when its estimated T is at least
``SPLIT_MIN_GAIN`` × R per chunk, i.e. when the saving T(1 − 1/k) clearly beats R — in practice
robust tuning over tens of flights per candidate, never the paper's single-scenario runs (T ≈ 30 ms
for 200 candidates on the step).
"""

from __future__ import annotations

import json
import threading
from collections.abc import Callable

import numpy as np

from quadtune.jobs.config import job_vehicle, stability_kwargs
from quadtune.model.params import QuadParams
from quadtune.tuning import Objective, PopulationCost

ROUND_TRIP_S = 0.05  # submit + gather of a few chunk tasks on a loaded 2-core loopback cluster (measured)
STEPS_PER_S = 6.0e6  # RK4 steps per second and thread: make bench's ~4,000 stable 30-s flights/s on 2 cores
SPLIT_MIN_GAIN = 4.0  # split when the estimated saving is at least this many round trips
MIN_CHUNK = 8  # candidates per chunk, at least

_objectives: dict[str, Objective] = {}
_lock = threading.Lock()


def objective_spec(config: dict) -> dict:
    """What a worker needs to build the job's objective (small and JSON-able: no arrays travel),
    the vehicle model included: a worker that built the default vehicle would tune another problem."""
    return {"scenarios": list(config["scenarios"]), "winds": list(config["wind_seeds"]) or [None],
            "alpha": config["alpha"], "duration": config["duration"], "vehicle": job_vehicle(config).to_dict(),
            **stability_kwargs(config)}


def _objective(spec_json: str) -> Objective:
    """One prepared ``Objective`` per spec and worker process (preparing flights costs ~ms each)."""
    with _lock:
        obj = _objectives.get(spec_json)
        if obj is None:
            spec = json.loads(spec_json)
            obj = _objectives[spec_json] = Objective(spec["scenarios"], spec["winds"], spec["alpha"], spec["duration"],
                                                     params=QuadParams.from_dict(spec["vehicle"]),
                                                     **stability_kwargs(spec))
        return obj


def evaluate_chunk(spec_json: str, rows: np.ndarray, reject_above: np.ndarray | None) -> PopulationCost:
    """The task body: ``Objective.evaluate`` on some rows of the population."""
    return _objective(spec_json).evaluate(rows, reject_above)


def split_chunks(config: dict, threads: int) -> int:
    """How many chunks to cut a job's populations into on ``threads`` worker threads (1: do not split).

    Estimated unsplit time T = population × flights × steps / STEPS_PER_S (no pruning assumed)."""
    if threads < 2:
        return 1
    spec = objective_spec(config)
    flights = len(spec["scenarios"]) * len(spec["winds"])
    steps = 0
    from quadtune.scenarios import get_scenario

    for scen in spec["scenarios"]:
        duration = spec["duration"] or get_scenario(scen).default_duration
        steps += int(duration / 0.01) * len(spec["winds"])
    t_unsplit = config["population"] * steps / STEPS_PER_S
    k = min(threads, config["population"] // MIN_CHUNK)
    if k < 2 or t_unsplit * (1 - 1 / k) < SPLIT_MIN_GAIN * ROUND_TRIP_S or flights < 2:
        return 1
    return k


def split_evaluator(config: dict, chunks: int) -> Callable[[np.ndarray, np.ndarray | None], PopulationCost]:
    """``tune(evaluate=...)`` for a task on a Dask worker: each iteration's rows go out as ``chunks``
    tasks; the calling task secedes from its thread while it waits, so the chunks can use it."""
    from distributed import get_client, rejoin, secede

    spec_json = json.dumps(objective_spec(config), sort_keys=True)

    def evaluate(population: np.ndarray, reject_above: np.ndarray | None) -> PopulationCost:
        client = get_client()
        parts = np.array_split(np.arange(len(population)), chunks)
        futures = [client.submit(evaluate_chunk, spec_json, population[idx],
                                 None if reject_above is None else np.asarray(reject_above)[idx], pure=False)
                   for idx in parts]
        secede()
        try:
            results = client.gather(futures)
        finally:
            rejoin()
        return PopulationCost(np.concatenate([r.cost for r in results]), np.concatenate([r.pruned for r in results]),
                              int(sum(r.steps for r in results)), np.concatenate([r.rejected for r in results]))

    return evaluate
