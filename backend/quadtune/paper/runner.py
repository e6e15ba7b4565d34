"""Run the protocol's tuning runs (algorithm × seed) and evaluate each tuned gain vector.

A run is a pure function of (config, algorithm, seed), so runs can go to a process pool: each
worker then uses one numba thread, since two processes × one thread beat one process × two
threads when the batch kernel's two chunks finish unevenly (measured: see experiments/README.md).
"""

from __future__ import annotations

import multiprocessing
import os
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor

from quadtune.paper.config import ProtocolConfig

Task = tuple[str, int]  # (algorithm, seed)


def tasks(config: ProtocolConfig) -> list[Task]:
    return [(alg, seed) for alg in config.algorithms for seed in config.seeds]


def run_one(config: ProtocolConfig, algorithm: str, seed: int) -> dict:
    """Tune once on the tuning scenario (eq. 6), then evaluate the gains on every scenario without
    and with wind. Returns plain JSON-able data: the tune result plus one metrics row per flight."""
    from quadtune.evaluation import evaluate_gains
    from quadtune.tuning import tune

    t0 = time.perf_counter()
    result = tune(
        algorithm, config.tuning_scenario, config.population, config.iterations, seed,
        alpha=config.alpha, hyper=config.hyper.get(algorithm),
    )
    rows = evaluate_gains(result.gains, config.scenarios, (None, config.wind_seed))
    doc = result.to_dict()
    doc["evaluations_rows"] = [
        {"scenario": e.scenario, "wind": e.wind, "wind_seed": e.wind_seed, "diverged": e.diverged, **e.metrics}
        for e in rows
    ]
    doc["wall_s"] = time.perf_counter() - t0
    return doc


def _worker_init() -> None:
    """One numba thread per worker process: the pool supplies the parallelism."""
    import numba

    numba.set_num_threads(1)


def _run_task(args: tuple[ProtocolConfig, str, int]) -> dict:
    return run_one(*args)


def choose_workers(config: ProtocolConfig) -> int:
    """``workers`` when given; "auto" → a process per core when there are at least as many runs as
    cores, else 1 (in-process, numba's own threads)."""
    if config.workers != "auto":
        return int(config.workers)
    cores = os.cpu_count() or 1
    return cores if len(tasks(config)) >= cores and cores > 1 else 1


def run_all(config: ProtocolConfig, progress: Callable[[str], None] | None = None) -> list[dict]:
    """Every (algorithm, seed) run, in ``tasks`` order whatever the pool's completion order."""
    todo = tasks(config)
    workers = choose_workers(config)
    say = progress or (lambda _msg: None)
    results: list[dict | None] = [None] * len(todo)
    if workers == 1:
        for i, (alg, seed) in enumerate(todo):
            results[i] = run_one(config, alg, seed)
            say(f"{alg} seed {seed}: J = {results[i]['cost']:.6g} ({results[i]['wall_s']:.1f} s)")
    else:
        ctx = multiprocessing.get_context("spawn")  # fresh interpreters: no forked numba threads
        with ProcessPoolExecutor(workers, mp_context=ctx, initializer=_worker_init) as pool:
            futures = {pool.submit(_run_task, (config, alg, seed)): i for i, (alg, seed) in enumerate(todo)}
            from concurrent.futures import as_completed

            for fut in as_completed(futures):
                i = futures[fut]
                results[i] = fut.result()
                alg, seed = todo[i]
                say(f"{alg} seed {seed}: J = {results[i]['cost']:.6g} ({results[i]['wall_s']:.1f} s)")
    return [r for r in results if r is not None]
