"""Studies of a job's best gains as background work of the service: Monte Carlo robustness studies
and RotorPy cross-checks.

A study is an ``analyses`` row (kind "robustness" or "crosscheck") that goes queued → running →
succeeded | failed. Each kind runs in one worker process of its own (spawned, so that the service's
threads are not forked and the kernel never holds the service's GIL; a cross-check's RotorPy flight
is seconds of Python that never waits behind a 500-vehicle study); only the service writes the row,
from the result the worker returns, and publishes an event named after the kind (``{"job_id",
"analysis"}``) on every change, which the SSE stream carries to dashboards. Studies left queued or
running when the service stopped are run again when it starts (they are deterministic: same
config, same numbers).
"""

from __future__ import annotations

import logging
import multiprocessing
import threading
from collections.abc import Callable
from concurrent.futures import Future, ProcessPoolExecutor

from sqlalchemy.orm import Session, sessionmaker

from quadtune.errors import Conflict, public_error
from quadtune.jobs.config import job_vehicle
from quadtune.jobs.events import EventBus, EventKind
from quadtune.store import repository as repo
from quadtune.store.models import Analysis, Job, Result
from quadtune.store.status import JobStatus
from quadtune.version import code_version

log = logging.getLogger("quadtune.studies")

MAX_PENDING = 4  # queued + running studies of one kind at once; more is a 409 (a study is seconds of CPU)
EVENT = EventKind.ROBUSTNESS
CROSSCHECK_EVENT = EventKind.CROSSCHECK
# The runner's config carries the studied job's vehicle under this key (read from the job at every
# launch, a restart's too; not stored in the study's own config): the study flies the vehicle the
# gains were tuned for, not the paper's
VEHICLE_KEY = "vehicle"


def run_study(gains: list[float], config: dict) -> tuple[dict, dict]:
    """In the worker: fly the study, return (summary, per-sample data) as JSON-able dicts."""
    from quadtune.analysis import robustness

    res = robustness(gains, config["scenario"], samples=config["samples"], seed=config["seed"],
                     spread=config["spread"], wind=True if config["wind"] else None,
                     params=config.get(VEHICLE_KEY))
    full = res.to_dict()
    data = {k: full[k] for k in ("metrics", "diverged", "params", "wind_seeds")}
    return res.summary(), data


def run_crosscheck(gains: list[float], config: dict) -> tuple[dict, dict | None]:
    """In the worker: fly the gains in RotorPy and in quadtune; the summary is the whole result."""
    from quadtune.external import crosscheck

    res = crosscheck(gains, config["scenario"], sim=config["sim"], mode=config["mode"],
                     params=config.get(VEHICLE_KEY), wind=config["wind_seed"], duration=config["duration"])
    return res.to_dict(), None


Runner = Callable[[list[float], dict], tuple[dict, dict | None]]


class Studies:
    """Queue and run the studies of one kind; ``submit`` is called by the API, results land through
    callbacks."""

    kind = repo.AnalysisKind.ROBUSTNESS
    event = EVENT
    label = "robustness studies"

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
            pending = [(a.id, a.job_id, a.config, _gains(s, a.job_id), _vehicle(s, a.job_id))
                       for a in repo.pending_studies(s, self.kind)]
        for analysis_id, job_id, config, gains, vehicle in pending:
            self._launch(analysis_id, job_id, config, gains, vehicle)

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
            if len(repo.pending_studies(s, self.kind)) >= self.max_pending:
                raise Conflict(f"{self.max_pending} {self.label} are already queued or running; try later")
            gains, vehicle = _gains(s, job_id), _vehicle(s, job_id)
            a = repo.create_study(s, job_id, config, code_version(), self.kind)
            data = repo.analysis_dict(a)
        self.events.publish(self.event, {"job_id": job_id, "analysis": data})
        self._launch(data["id"], job_id, config, gains, vehicle)
        return data

    def _ensure_pool(self) -> ProcessPoolExecutor:
        with self._lock:
            if self._pool is None:
                self._pool = ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("spawn"))
            return self._pool

    def _launch(self, analysis_id: int, job_id: int, config: dict, gains: list[float] | None,
                vehicle: dict | None) -> None:
        if gains is None:
            self._finish(analysis_id, job_id, error="the job's result is gone")
            return
        with self.factory.begin() as s:
            a = s.get(Analysis, analysis_id)
            if a is not None:
                a.status = JobStatus.RUNNING
                data = repo.analysis_dict(a)
        self.events.publish(self.event, {"job_id": job_id, "analysis": data})
        future = self._ensure_pool().submit(self.runner(), gains, {**config, VEHICLE_KEY: vehicle})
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
            self.events.publish(self.event, {"job_id": job_id, "analysis": data})

    def runner(self) -> Runner:
        """The function the worker runs (module-level, so that the spawned process can import it)."""
        return run_study


class RobustnessStudies(Studies):
    """Monte Carlo robustness studies (``quadtune.robustness``)."""


class Crosschecks(Studies):
    """RotorPy cross-checks (``quadtune.crosscheck``); refused with a 409 where rotorpy is missing."""

    kind = repo.AnalysisKind.CROSSCHECK
    event = CROSSCHECK_EVENT
    label = "cross-checks"

    def submit(self, job_id: int, config: dict) -> dict:
        from quadtune.external import rotorpy_available

        if (missing := rotorpy_available()) is not None:
            raise Conflict(f"this service cannot cross-check: {missing}")
        return super().submit(job_id, config)

    def runner(self) -> Runner:
        return run_crosscheck


def _vehicle(s: Session, job_id: int) -> dict | None:
    """The vehicle the job was tuned for (``QuadParams.to_dict``), or None (the paper's) for a job gone."""
    job = s.get(Job, job_id)
    return None if job is None else job_vehicle(job.config).to_dict()


def _gains(s: Session, job_id: int) -> list[float] | None:
    result = s.get(Result, job_id)
    return None if result is None else result.gains
