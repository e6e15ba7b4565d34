"""Monte Carlo robustness studies of a job's best gains, as background work of the service.

A study is an ``analyses`` row (kind "robustness") that goes queued → running → succeeded | failed.
It runs in one worker process of its own (spawned, so that the service's threads are not forked
and the kernel never holds the service's GIL); only the service writes the row, from the result
the worker returns, and publishes a ``robustness`` event (``{"job_id", "analysis"}``) on every
change, which the SSE stream carries to dashboards. Studies left queued or running when the
service stopped are run again when it starts (they are deterministic: same seed, same numbers).
"""

from __future__ import annotations

import logging
import multiprocessing
import threading
from concurrent.futures import Future, ProcessPoolExecutor

from sqlalchemy.orm import Session, sessionmaker

from quadtune.errors import Conflict, public_error
from quadtune.jobs.events import EventBus
from quadtune.store import repository as repo
from quadtune.store.models import Analysis, Result
from quadtune.store.status import JobStatus
from quadtune.version import code_version

log = logging.getLogger("quadtune.studies")

MAX_PENDING = 4  # queued + running studies at once; more is a 409 (a study is seconds of CPU)
EVENT = "robustness"


def run_study(gains: list[float], config: dict) -> tuple[dict, dict]:
    """In the worker: fly the study, return (summary, per-sample data) as JSON-able dicts."""
    from quadtune.analysis import robustness

    res = robustness(gains, config["scenario"], samples=config["samples"], seed=config["seed"],
                     spread=config["spread"], wind=True if config["wind"] else None)
    full = res.to_dict()
    data = {k: full[k] for k in ("metrics", "diverged", "params", "wind_seeds")}
    return res.summary(), data


class RobustnessStudies:
    """Queue and run studies; ``submit`` is called by the API, results land through callbacks."""

    def __init__(self, session_factory: sessionmaker[Session], events: EventBus, max_pending: int = MAX_PENDING):
        self.factory = session_factory
        self.events = events
        self.max_pending = max_pending
        self._pool: ProcessPoolExecutor | None = None
        self._lock = threading.Lock()
        self._futures: dict[int, Future] = {}

    def start(self) -> None:
        """Run again whatever was queued or running when the service last stopped."""
        with self.factory.begin() as s:
            pending = [(a.id, a.job_id, a.config, _gains(s, a.job_id)) for a in repo.pending_studies(s)]
        for analysis_id, job_id, config, gains in pending:
            self._launch(analysis_id, job_id, config, gains)

    def stop(self) -> None:
        """Stop the worker; unfinished studies stay queued/running in the store for the next start."""
        with self._lock:
            pool, self._pool = self._pool, None
            self._futures.clear()
        if pool is not None:
            # the worker may be seconds into a study: stop it now rather than wait for it
            procs = list((getattr(pool, "_processes", None) or {}).values())
            pool.shutdown(wait=False, cancel_futures=True)
            for proc in procs:
                proc.terminate()
                proc.join(timeout=10)

    def submit(self, job_id: int, config: dict) -> dict:
        """Queue a study of job ``job_id`` (which must have succeeded); returns its analysis dict."""
        with self.factory.begin() as s:
            job = repo.get_job(s, job_id)
            if job is None or job.status != JobStatus.SUCCEEDED:
                raise Conflict(f"job {job_id} has no result to study (status {getattr(job, 'status', None)})")
            if len(repo.pending_studies(s)) >= self.max_pending:
                raise Conflict(f"{self.max_pending} robustness studies are already queued or running; try later")
            gains = _gains(s, job_id)
            a = repo.create_study(s, job_id, config, code_version())
            data = repo.analysis_dict(a)
        self.events.publish(EVENT, {"job_id": job_id, "analysis": data})
        self._launch(data["id"], job_id, config, gains)
        return data

    def _ensure_pool(self) -> ProcessPoolExecutor:
        with self._lock:
            if self._pool is None:
                self._pool = ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("spawn"))
            return self._pool

    def _launch(self, analysis_id: int, job_id: int, config: dict, gains: list[float] | None) -> None:
        if gains is None:
            self._finish(analysis_id, job_id, error="the job's result is gone")
            return
        with self.factory.begin() as s:
            a = s.get(Analysis, analysis_id)
            if a is not None:
                a.status = JobStatus.RUNNING
                data = repo.analysis_dict(a)
        self.events.publish(EVENT, {"job_id": job_id, "analysis": data})
        future = self._ensure_pool().submit(run_study, gains, config)
        with self._lock:
            self._futures[analysis_id] = future
        future.add_done_callback(lambda f: self._done(analysis_id, job_id, f))

    def _done(self, analysis_id: int, job_id: int, future: Future) -> None:
        with self._lock:
            if self._futures.pop(analysis_id, None) is None:
                return  # stopped: the row stays pending and runs again at the next start
        if future.cancelled():
            return
        exc = future.exception()
        if exc is not None:
            log.error("robustness study %d of job %d failed", analysis_id, job_id, exc_info=exc)
            self._finish(analysis_id, job_id, error=public_error(exc))
            return
        summary, data = future.result()
        self._finish(analysis_id, job_id, summary=summary, data=data)

    def _finish(self, analysis_id: int, job_id: int, **outcome) -> None:
        with self.factory.begin() as s:
            a = repo.finish_study(s, analysis_id, **outcome)
            data = None if a is None else repo.analysis_dict(a)
        if data is not None:
            self.events.publish(EVENT, {"job_id": job_id, "analysis": data})


def _gains(s: Session, job_id: int) -> list[float] | None:
    result = s.get(Result, job_id)
    return None if result is None else result.gains
