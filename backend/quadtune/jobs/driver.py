"""Run jobs to their end without the HTTP server: the service's own ``JobManager`` (one writer,
dispatch in order, checkpoints, resume) over any ``Executor``, driven from a command line.

``quadtune paper`` uses this, so a paper run and a service experiment are the same pipeline:
jobs in a store → ``Executor`` → the worker's ``run_job`` → rows in the store.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence

from sqlalchemy.orm import Session, sessionmaker

from quadtune.jobs.events import EventBus
from quadtune.jobs.executor import Executor
from quadtune.jobs.manager import JobManager
from quadtune.store import repository as repo
from quadtune.store.status import FINISHED, JobStatus


class JobsFailed(RuntimeError):
    """Some jobs ended failed or cancelled; the message names the first and its error."""


def make_manager(factory: sessionmaker[Session], executor: Executor) -> JobManager:
    """A manager of its own event bus, for ``run_jobs``."""
    return JobManager(factory, executor, EventBus())


def run_jobs(
    manager: JobManager,
    job_ids: Sequence[int],
    on_finished: Callable[[dict], None] | None = None,
) -> list[dict]:
    """Start ``manager`` (not yet started), wait until every job of ``job_ids`` is finished, stop it.

    Returns the jobs' dicts (docs/api.md) in ``job_ids`` order; raises ``JobsFailed`` when one did not
    succeed. Ctrl-C stops gracefully: running jobs checkpoint and go back to the queue, so running
    the same store again resumes them."""
    wanted = set(job_ids)
    done = threading.Event()
    finished: set[int] = set()
    lock = threading.Lock()

    def listener(kind: str, data: dict) -> None:
        if kind != "job" or data.get("id") not in wanted or data.get("status") not in FINISHED:
            return
        with lock:
            if data["id"] in finished:
                return
            finished.add(data["id"])
            if finished >= wanted:
                done.set()
        if on_finished is not None:
            on_finished(data)

    factory = manager.factory
    with factory.begin() as s:  # jobs already finished (a resumed run) count at once
        for job in repo.list_jobs(s, ids=list(wanted), limit=len(wanted) + 1)[0]:
            if job.status in FINISHED:
                finished.add(job.id)
    if finished >= wanted:
        done.set()
    manager.events.listen(listener)
    if not done.is_set():
        manager.start()
        try:
            while not done.wait(timeout=1.0):
                pass
        finally:
            manager.stop()
    with factory.begin() as s:
        jobs, _ = repo.list_jobs(s, ids=list(wanted), limit=len(wanted) + 1, newest_first=False)
        dicts = {d["id"]: d for d in repo.jobs_dicts(s, jobs)}
    out = [dicts[i] for i in job_ids if i in dicts]
    bad = [d for d in out if d["status"] != JobStatus.SUCCEEDED]
    if bad:
        first = bad[0]
        detail = (first["error"] or "").strip().splitlines()
        raise JobsFailed(f"{len(bad)} job(s) did not succeed; job {first['id']} ({first['label']}) is "
                         f"{first['status']}{': ' + detail[0] if detail else ''}")
    return out
