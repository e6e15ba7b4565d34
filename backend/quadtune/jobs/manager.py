"""The job manager: the service process's one writer. It commits submissions, dispatches queued
jobs to an executor in order, and turns the workers' messages into rows and events.

One thread (``_loop``) owns the executor: it alternates between draining messages (written in one
short transaction per batch) and dispatching. Request threads only commit submissions and
cancellations, then publish; the loop picks queued jobs up within ``POLL_S``.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Sequence

from sqlalchemy.orm import Session, sessionmaker

from quadtune.errors import Conflict, NotFound
from quadtune.jobs.events import EventBus
from quadtune.jobs.executor import Executor, Task
from quadtune.jobs.messages import Checkpoint, Died, Done, Failed, Idle, Message, Progress, Ready, Stopped, StopReason
from quadtune.store import repository as repo
from quadtune.store.status import FINISHED, RETRYABLE, JobStatus
from quadtune.version import code_version

log = logging.getLogger("quadtune.jobs")
POLL_S = 0.2
SHUTDOWN_GRACE_S = 15.0


class JobManager:
    def __init__(self, session_factory: sessionmaker[Session], executor: Executor, events: EventBus | None = None):
        self.factory = session_factory
        self.executor = executor
        self.events = events or EventBus()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._iterations: dict[int, int] = {}  # running job → its iteration budget (for progress events)
        self._running: set[int] = set()

    # -- life cycle ---------------------------------------------------------------------------
    def start(self) -> None:
        with self.factory.begin() as s:
            requeued = repo.requeue_running(s)
        if requeued:
            log.warning("requeued %d job(s) left running by the last run: %s", len(requeued), requeued)
        self.executor.start()
        self._thread = threading.Thread(target=self._loop, name="quadtune-jobs", daemon=True)
        self._thread.start()

    def stop(self) -> None:
        """Graceful shutdown (SIGTERM): running jobs checkpoint, go back to the queue, workers exit."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=SHUTDOWN_GRACE_S + 10)

    def _loop(self) -> None:
        while not self._stop.is_set():
            try:
                self._handle(self.executor.messages(POLL_S))
                self._dispatch()
            except Exception:  # keep serving; a transient DB error must not stop the queue
                log.exception("job loop error")
                time.sleep(POLL_S)
        self._drain_for_shutdown()

    def _drain_for_shutdown(self) -> None:
        for job_id in list(self._running):
            self.executor.stop_job(job_id, StopReason.SHUTDOWN)
        deadline = time.monotonic() + SHUTDOWN_GRACE_S
        while self._running and time.monotonic() < deadline:
            self._handle(self.executor.messages(POLL_S))
        with self.factory.begin() as s:
            repo.requeue_running(s)
        self.executor.shutdown()

    # -- dispatch and messages ----------------------------------------------------------------
    def _dispatch(self) -> None:
        while self.executor.free_slots() > 0 and not self._stop.is_set():
            with self.factory.begin() as s:
                claimed = repo.claim_next(s)
                if claimed is None:
                    return
                job, state = claimed
                task = Task(job.id, job.config, state)
                data = repo.job_dict(s, job)
            self._iterations[job.id] = job.iterations
            self._running.add(job.id)
            self.executor.submit(task)
            self.events.publish("job", data)

    def _handle(self, messages: Sequence[Message]) -> None:
        """Write one batch of messages in one transaction, then publish their events."""
        if not messages:
            return
        progress: dict[int, list[dict]] = {}
        changed: list[int] = []
        with self.factory.begin() as s:
            for msg in messages:
                match msg:
                    case Progress(job_id=job_id):
                        progress.setdefault(job_id, []).append(msg.row())
                        continue
                    case Ready() | Idle():  # the pool's bookkeeping: nothing to store
                        continue
                # keep row order: a job's pending progress rows go in before its checkpoint or end
                repo.record_progress(s, msg.job_id, progress.pop(msg.job_id, []))
                match msg:
                    case Checkpoint(job_id=job_id, iteration=iteration, state_json=state_json):
                        repo.save_checkpoint(s, job_id, iteration, state_json)
                    case Done(job_id=job_id, result=result, evaluations=evaluations, trajectories=trajectories):
                        repo.record_success(s, job_id, result, evaluations, trajectories)
                        changed.append(job_id)
                    case Stopped(job_id=job_id, reason=StopReason.SHUTDOWN):
                        repo.set_status(s, job_id, JobStatus.QUEUED, (JobStatus.RUNNING,))
                        changed.append(job_id)
                    case Stopped(job_id=job_id):
                        repo.finish_job(s, job_id, JobStatus.CANCELLED)
                        changed.append(job_id)
                    case Failed(job_id=job_id, error=error):
                        repo.finish_job(s, job_id, JobStatus.FAILED, error=error[:10_000])
                        changed.append(job_id)
                    case Died(job_id=job_id, exit_code=code):
                        repo.finish_job(s, job_id, JobStatus.FAILED, error=f"worker process died (exit code {code})")
                        changed.append(job_id)
            for job_id, rows in progress.items():
                repo.record_progress(s, job_id, rows)
            job_dicts = [repo.job_dict(s, j) for j in (repo.get_job(s, i) for i in changed) if j is not None]
        for msg in messages:
            if isinstance(msg, Progress):
                self._publish_progress(msg)
        for data in job_dicts:
            self._running.discard(data["id"])
            self._iterations.pop(data["id"], None)
            self.events.publish("job", data)

    def _publish_progress(self, p: Progress) -> None:
        iterations = self._iterations.get(p.job_id)
        done = p.iteration + 1
        eta = None
        if iterations and done > 0 and p.elapsed_s > 0:
            eta = p.elapsed_s / done * max(iterations - done, 0)
        self.events.publish("progress", {
            "job_id": p.job_id, "iteration": done, "iterations": iterations, "best_cost": p.best_cost,
            "mean_cost": p.mean_cost, "evaluations": p.evaluations, "elapsed_s": p.elapsed_s, "eta_s": eta,
        })

    # -- commands from the API ----------------------------------------------------------------
    def submit(self, config: dict, *, experiment_id: int | None = None, label: str = "") -> dict:
        """Commit a queued job (before the API answers) and announce it."""
        with self.factory.begin() as s:
            job = repo.create_job(s, config, code_version=code_version(), experiment_id=experiment_id, label=label)
            data = repo.job_dict(s, job)
        self.events.publish("job", data)
        return data

    def submit_batch(self, name: str, preset: str | None, exp_config: dict,
                     jobs: Sequence[tuple[dict, str]]) -> dict:
        """An experiment and all its jobs in one transaction: a batch is queued whole or not at all."""
        with self.factory.begin() as s:
            exp = repo.create_experiment(s, name, preset, exp_config)
            created = [repo.create_job(s, cfg, code_version=code_version(), experiment_id=exp.id, label=label)
                       for cfg, label in jobs]
            out = repo.experiment_dict(s, exp)
            out["jobs"] = repo.jobs_dicts(s, created)
        for data in out["jobs"]:
            self.events.publish("job", data)
        return out

    def cancel(self, job_id: int) -> dict:
        with self.factory.begin() as s:
            job = _existing_job(s, job_id)
            if job.status in FINISHED:
                raise Conflict(f"job {job_id} is already {job.status}")
            repo.finish_job(s, job_id, JobStatus.CANCELLED, from_statuses=(JobStatus.QUEUED, JobStatus.RUNNING))
            s.refresh(job)
            data = repo.job_dict(s, job)
        self.executor.stop_job(job_id, StopReason.CANCEL)  # no-op when it was still queued
        self.events.publish("job", data)
        return data

    def retry(self, job_id: int) -> dict:
        with self.factory.begin() as s:
            job = _existing_job(s, job_id)
            if job.status not in RETRYABLE:
                raise Conflict(f"job {job_id} is {job.status}; only failed or cancelled jobs can be retried")
            new = repo.create_job(s, job.config, code_version=code_version(), experiment_id=job.experiment_id,
                                  label=job.label)
            data = repo.job_dict(s, new)
        self.events.publish("job", data)
        return data

    def delete(self, job_id: int) -> None:
        with self.factory.begin() as s:
            job = _existing_job(s, job_id)
            if not repo.delete_job(s, job_id):
                raise Conflict(f"job {job_id} is {job.status}; cancel it first")
        self.events.publish("deleted", {"job_id": job_id})

    def delete_experiment(self, exp_id: int) -> None:
        from quadtune.store.models import Experiment

        with self.factory.begin() as s:
            if s.get(Experiment, exp_id) is None:
                raise NotFound(f"experiment {exp_id} not found")
            jobs, _ = repo.list_jobs(s, experiment_id=exp_id, limit=100_000)
            job_ids = [j.id for j in jobs]
            if not repo.delete_experiment(s, exp_id):
                raise Conflict(f"experiment {exp_id} still has queued or running jobs")
        for job_id in job_ids:  # its jobs went with it: tell the open pages
            self.events.publish("deleted", {"job_id": job_id})

    def annotate(self, job_id: int, *, label: str | None = None, tags: list[str] | None = None,
                 notes: str | None = None) -> dict:
        """Change a job's label, tags or notes; every open page hears of it."""
        with self.factory.begin() as s:
            job = _existing_job(s, job_id)
            repo.annotate_job(s, job_id, label=label, tags=tags, notes=notes)
            data = repo.job_dict(s, job)
        self.events.publish("job", data)
        return data


def _existing_job(s, job_id: int):
    """The job, or ``NotFound`` (the API turns it into a 404)."""
    job = repo.get_job(s, job_id)
    if job is None:
        raise NotFound(f"job {job_id} not found")
    return job
