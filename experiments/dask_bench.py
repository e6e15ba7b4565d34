"""Dask executor benchmark (issue 10): a benchmark, not a test. Starts its own local cluster(s) on
127.0.0.1 with Dask's CLI (``dask scheduler`` + ``dask worker --nthreads 1``) and prints:

  1. the per-job overhead of the Dask path against the local pool: the wall time per extra job of
     a batch of tiny jobs (population 4, 1 iteration, one evaluation flight), taken as the slope
     between a batch of 2 and a batch of 12 so that start-up does not count;
  2. the round trip of one split iteration: submitting k chunk tasks and gathering their results,
     with a trivially small chunk (median of 30), for k = 1, 2, 4 — the R of ``jobs/dask_split.py``;
  3. the paper protocol at a small budget on 1, 2 and 4 local Dask workers, and its speed-up.

Run: ``.venv/bin/python experiments/dask_bench.py`` (``--quick`` skips section 3).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.support.dask_cluster import dask_cluster  # noqa: E402 - the same cluster the tests use

TINY = {"population": 4, "iterations": 1}
PAPER_SMALL = {"name": "bench", "algorithms": ["fpa", "pso"], "seeds": [0, 1, 2, 3], "population": 200,
               "iterations": 60, "tuning_scenarios": ["step"], "robust": None}  # 8 jobs


def _batch_wall(executor, n_jobs: int, folder: Path) -> float:
    from quadtune.jobs import normalize_config
    from quadtune.jobs.driver import make_manager, run_jobs
    from quadtune.store import open_store

    engine, factory = open_store(f"sqlite:///{folder / f'jobs-{n_jobs}-{time.time_ns()}.sqlite3'}")
    manager = make_manager(factory, executor)
    jobs = [(normalize_config("fpa", ["step"], TINY["population"], TINY["iterations"], seed,
                              eval_scenarios=["step"]), f"tiny {seed}") for seed in range(n_jobs)]
    ids = [j["id"] for j in manager.submit_batch("bench", None, {}, jobs)["jobs"]]
    t0 = time.perf_counter()
    run_jobs(manager, ids)
    wall = time.perf_counter() - t0
    engine.dispose()
    return wall


def per_job_overhead(folder: Path) -> None:
    from quadtune.jobs import LocalProcessExecutor
    from quadtune.jobs.dask_executor import DaskExecutor

    print("1. per-job wall time of tiny jobs (slope between batches of 2 and 12 jobs)")
    with dask_cluster(folder / "c1", n_workers=1) as cl:
        rows = {}
        for name, make in (("local pool, 1 process", lambda: LocalProcessExecutor(1)),
                           ("Dask, 1 worker", lambda: DaskExecutor(cl.address))):
            _batch_wall(make(), 1, folder)  # warm: numba cache, worker imports
            small, big = _batch_wall(make(), 2, folder), _batch_wall(make(), 12, folder)
            rows[name] = (big - small) / 10
            print(f"   {name:<24} batch of 2: {small:6.2f} s, of 12: {big:6.2f} s "
                  f"→ {rows[name] * 1000:7.1f} ms per job")
        local, dask = rows.values()
        print(f"   Dask path overhead per job: {(dask - local) * 1000:+.1f} ms ({dask / local:.2f}× the local pool)")


def round_trip(folder: Path) -> None:
    from quadtune.jobs import normalize_config
    from quadtune.jobs.dask_split import evaluate_chunk, objective_spec

    print("2. round trip of a split iteration (k chunk tasks of 1 candidate each, submit + gather)")
    config = normalize_config("fpa", ["step"], 8, 1, 0, duration=0.05)
    import json

    spec = json.dumps(objective_spec(config), sort_keys=True)
    rows = np.full((1, 18), 1.0)
    with dask_cluster(folder / "c2", n_workers=2) as cl, cl.client() as c:
        for k in (1, 2, 4):
            times = []
            for _ in range(31):
                t0 = time.perf_counter()
                c.gather([c.submit(evaluate_chunk, spec, rows, None, pure=False) for _ in range(k)])
                times.append(time.perf_counter() - t0)
            print(f"   k = {k}: median {statistics.median(times[1:]) * 1000:6.1f} ms, "
                  f"min {min(times[1:]) * 1000:6.1f} ms (from the client; a task on a worker adds one hop)")


def paper_speedup(folder: Path) -> None:
    from quadtune.paper import ProtocolConfig, run_protocol

    jobs = len(PAPER_SMALL["algorithms"]) * len(PAPER_SMALL["seeds"])
    print(f"3. paper protocol {PAPER_SMALL['population']} × {PAPER_SMALL['iterations']}, {jobs} jobs, "
          "on n local Dask workers (--nthreads 1)")
    walls = {}
    for n in (1, 2, 4):
        with dask_cluster(folder / f"p{n}", n_workers=n) as cl:
            out = folder / f"paper-{n}"
            t0 = time.perf_counter()
            run_protocol(ProtocolConfig.from_dict({**PAPER_SMALL, "out": str(out)}), dask_scheduler=cl.address)
            walls[n] = time.perf_counter() - t0
            tables = [line for line in (out / "report.md").read_text().splitlines() if line.startswith("|")]
            same = "" if n == 1 else (" (tables identical to 1 worker)" if tables == walls.get("tables")
                                      else " (TABLES DIFFER)")
            walls.setdefault("tables", tables)
            print(f"   {n} worker(s): {walls[n]:6.1f} s, speed-up {walls[1] / walls[n]:.2f}×{same}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="skip the paper protocol section")
    args = ap.parse_args()
    import os

    print(f"{os.cpu_count()} CPU(s); load average {os.getloadavg()[0]:.1f} at start")
    with tempfile.TemporaryDirectory(prefix="quadtune-dask-bench-") as tmp:
        folder = Path(tmp)
        per_job_overhead(folder)
        round_trip(folder)
        if not args.quick:
            paper_speedup(folder)
    print(f"load average {os.getloadavg()[0]:.1f} at the end")


if __name__ == "__main__":
    main()
