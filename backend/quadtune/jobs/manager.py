"""The job manager: the service process's one writer. It commits submissions, dispatches queued
jobs to an executor in order, and turns the workers' messages into rows and events.

One thread (``_loop``) owns the executor: it alternates between draining messages (written in one
short transaction per batch) and dispatching. Request threads only commit submissions and
cancellations, then publish; the loop picks queued jobs up within ``POLL_S``.
"""

from __future__ import annotations

import logging
import os
import socket
import threading
import time
import uuid
from collections.abc import Sequence

from sqlalchemy.orm import Session, sessionmaker

from quadtune.errors import Conflict, NotFound, one_line
from quadtune.jobs.events import EventBus
from quadtune.jobs.executor import Executor, Task
from quadtune.jobs.journal import SuccessJournal, storage_reason
from quadtune.jobs.messages import Checkpoint, Died, Done, Failed, Idle, Message, Progress, Ready, Stopped, StopReason
from quadtune.store import repository as repo
from quadtune.store.folder import IdRecord
from quadtune.store.models import Checkpoint as CheckpointRow
from quadtune.store.status import FINISHED, RETRYABLE, JobStatus
from quadtune.version import code_version

log = logging.getLogger("quadtune.jobs")
POLL_S = 0.2
SHUTDOWN_GRACE_S = 15.0
MAX_ATTEMPTS = 3  # starts of one job after which a worker death fails it (attempts counts starts)
HEARTBEAT_S = 120.0  # a worker silent this long (and HEARTBEAT_FACTOR × its slowest gap) is abandoned
HEARTBEAT_FACTOR = 10.0
LEASE_S = 30.0  # a job's lease: renewed every LEASE_S / 3; a peer takes over one expired this long
STARTUP_GRACE_S = 300.0  # extra silence before a job's first message (worker start) and after its last iteration


class JobManager:
    def __init__(self, session_factory: sessionmaker[Session], executor: Executor, events: EventBus | None = None,
                 *, max_attempts: int = MAX_ATTEMPTS, heartbeat_s: float = HEARTBEAT_S,
                 journal: SuccessJournal | None = None, ids: IdRecord | None = None,
                 shared: bool = False, lease_s: float = LEASE_S):
        self.factory = session_factory
        self.executor = executor
        self.events = events or EventBus()
        self.max_attempts = max(1, int(max_attempts))
        self.heartbeat_s = float(heartbeat_s)
        self.journal = journal
        self.ids = ids  # the data folder's record of ids handed out (store.folder), after each commit
        # leases (docs/service.md, "Several servers, one database"): ``shared`` when other servers may
        # use the same database (PostgreSQL); then only expired leases are taken over, never a live peer's
        self.shared = shared
        self.lease_s = float(lease_s)
        self.owner = f"{socket.gethostname()[:40]}:{os.getpid()}:{uuid.uuid4().hex[:8]}"
        self._leases_at = 0.0
        self._last_seen: dict[int, float] = {}  # running job → when its worker last sent anything
        self._longest_gap: dict[int, float] = {}
        self._abandoned: set[int] = set()
        self._finishing: set[int] = set()  # all iterations reported: evaluating the best gains
        self._unstorable: dict[int, str] = {}  # ended jobs whose "failed" could not be written yet
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._iterations: dict[int, int] = {}  # running job → its iteration budget (for progress events)
        self._running: set[int] = set()

    # -- life cycle ---------------------------------------------------------------------------
    def start(self) -> None:
        with self.factory.begin() as s:
            requeued = repo.requeue_running(s, expired_only=self.shared)
            lost = self.journal.lost(s) if self.journal is not None else {}
        if requeued:
            log.warning("requeued %d job(s) left running by %s: %s", len(requeued),
                        "servers whose leases expired" if self.shared else "the last run", requeued)
        if lost:
            log.warning("the database has lost results it had committed (a deleted or damaged write-ahead log?): "
                        "job(s) reported succeeded are now %s; they run again",
                        ", ".join(f"{i} {st}" for i, st in sorted(lost.items())))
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
                self._retry_unstorable()
                self._check_heartbeats()
                self._keep_leases()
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
            repo.requeue_running(s, owner=self.owner if self.shared else None)
        self.executor.shutdown()

    # -- dispatch and messages ----------------------------------------------------------------
    def _dispatch(self) -> None:
        while self.executor.free_slots() > 0 and not self._stop.is_set():
            with self.factory.begin() as s:
                claimed = repo.claim_next(s, self.owner, self.lease_s)
                if claimed is None:
                    return
                job, state = claimed
                task = Task(job.id, job.config, state)
                data = repo.job_dict(s, job)
            self._iterations[job.id] = job.iterations
            self._running.add(job.id)
            self._last_seen[job.id] = time.monotonic()
            self._longest_gap.pop(job.id, None)
            self._abandoned.discard(job.id)
            self._finishing.discard(job.id)
            self.executor.submit(task)
            self.events.publish("job", data)

    def _handle(self, messages: Sequence[Message]) -> None:
        """Store a batch of messages, one short transaction per job, then publish their events.

        A write that fails (a full disk, a read-only folder, a value the database refuses) costs
        only that job's messages: the batch's other jobs are stored. The failed job's messages are
        retried one by one; a final message that still cannot be stored ends the job ``failed``
        with the reason (``_fail_unstorable``), so no job stays ``running`` without a worker."""
        if not messages:
            return
        now = time.monotonic()
        groups: dict[int, list[Message]] = {}
        for msg in messages:
            if isinstance(msg, Ready | Idle):  # the pool's bookkeeping: nothing to store
                continue
            self._heard_from(msg.job_id, now)
            if isinstance(msg, Progress) and msg.iteration + 1 >= self._iterations.get(msg.job_id, 0) > 0:
                self._finishing.add(msg.job_id)
            groups.setdefault(msg.job_id, []).append(msg)
        job_dicts = [d for job_id, msgs in groups.items() if (d := self._store(job_id, msgs)) is not None]
        for msg in messages:
            if isinstance(msg, Progress):
                self._publish_progress(msg)
        for data in job_dicts:
            if data["status"] != JobStatus.RUNNING:
                self._forget(data["id"])
            self.events.publish("job", data)

    def _store(self, job_id: int, msgs: list[Message]) -> dict | None:
        """One job's messages in one transaction; on failure, each on its own. The job's dict when
        its state changed (it ended, or went back to the queue), else None."""
        try:
            return self._write(job_id, msgs)
        except Exception as exc:  # any failed write: isolate it to this job
            log.warning("job %d: storing %d message(s) failed (%s); retrying them one by one",
                        job_id, len(msgs), storage_reason(exc))
        changed = None
        for msg in msgs:
            try:
                changed = self._write(job_id, [msg]) or changed
            except Exception as exc:
                reason = storage_reason(exc)
                log.error("job %d: could not store its %s message: %s", job_id, type(msg).__name__, reason)
                if not isinstance(msg, Progress | Checkpoint):  # its end: the job must not stay running
                    return self._fail_unstorable(job_id, f"the job's outcome could not be stored: {reason}")
        return changed

    def _write(self, job_id: int, msgs: Sequence[Message]) -> dict | None:
        changed = False
        with self.factory.begin() as s:
            rows: list[dict] = []
            for msg in msgs:
                if isinstance(msg, Progress):
                    rows.append(msg.row())
                    continue
                repo.record_progress(s, job_id, rows)  # keep row order: rows go in before what follows
                rows = []
                match msg:
                    case Checkpoint(iteration=iteration, state_json=state_json):
                        repo.save_checkpoint(s, job_id, iteration, state_json)
                        continue
                    case Done(result=result, evaluations=evaluations, trajectories=trajectories):
                        repo.record_success(s, job_id, result, evaluations, trajectories)
                    case Stopped(reason=StopReason.SHUTDOWN):
                        repo.set_status(s, job_id, JobStatus.QUEUED, (JobStatus.RUNNING,))
                    case Stopped():
                        if not repo.finish_job(s, job_id, JobStatus.CANCELLED):
                            self._forget(job_id)  # ``cancel`` ended it and published it: no second event
                            continue
                    case Failed(error=error, trace=trace):
                        if trace:
                            log.error("job %d failed: %s\n%s", job_id, error, trace.rstrip())
                        repo.finish_job(s, job_id, JobStatus.FAILED, error=one_line(error))
                    case Died(exit_code=code):
                        self._after_death(s, job_id, code)
                changed = True
            repo.record_progress(s, job_id, rows)
            job = repo.get_job(s, job_id) if changed else None
            data = repo.job_dict(s, job) if job is not None else None
        if data is not None and data["status"] == JobStatus.SUCCEEDED and self.journal is not None:
            self.journal.succeeded(job_id)
        return data

    def _after_death(self, s: Session, job_id: int, exit_code: int | None) -> None:
        """The worker running ``job_id`` is gone (killed, crashed, or abandoned as silent): resume the
        job from its last checkpoint on a fresh worker, or fail it after ``max_attempts`` starts."""
        job = repo.get_job(s, job_id)
        if job is None or job.status != JobStatus.RUNNING:
            return  # it ended (or was cancelled) before the worker went
        ckpt = s.get(CheckpointRow, job_id)
        at = ckpt.iteration if ckpt is not None else 0
        if job.attempts < self.max_attempts:
            repo.set_status(s, job_id, JobStatus.QUEUED, (JobStatus.RUNNING,))
            log.warning("job %d: its worker died (exit code %s) on attempt %d of %d; resuming from iteration %d",
                        job_id, exit_code, job.attempts, self.max_attempts, at)
        else:
            repo.finish_job(s, job_id, JobStatus.FAILED,
                            error=f"worker process died (exit code {exit_code}) on each of {job.attempts} attempts; "
                                  f"last checkpoint at iteration {at}")

    def _fail_unstorable(self, job_id: int, reason: str) -> dict | None:
        """End a job whose outcome cannot be stored as ``failed`` with the reason. When even that
        write fails (the disk is still full), keep trying on every loop turn."""
        try:
            with self.factory.begin() as s:
                repo.finish_job(s, job_id, JobStatus.FAILED, error=one_line(reason))
                job = repo.get_job(s, job_id)
                data = repo.job_dict(s, job) if job is not None else None
        except Exception as exc:
            log.error("job %d: could not even mark it failed (%s); will retry", job_id, storage_reason(exc))
            self._unstorable[job_id] = reason
            return None
        self._unstorable.pop(job_id, None)
        return data

    def _retry_unstorable(self) -> None:
        for job_id, reason in list(self._unstorable.items()):
            data = self._fail_unstorable(job_id, reason)
            if data is not None:
                self._forget(job_id)
                self.events.publish("job", data)

    # -- leases -------------------------------------------------------------------------------
    def _keep_leases(self) -> None:
        """Every third of ``lease_s``: renew this server's leases on its running jobs and, on a
        shared database, take over (requeue) jobs whose lease expired — a peer that died; they
        resume from their checkpoint to the identical result."""
        now = time.monotonic()
        if now - self._leases_at < self.lease_s / 3:
            return
        self._leases_at = now
        with self.factory.begin() as s:
            repo.renew_leases(s, self.owner, sorted(self._running), self.lease_s)
            taken = repo.requeue_running(s, expired_only=True) if self.shared else []
        if taken:
            log.warning("took over %d job(s) whose server's lease expired: %s", len(taken), taken)

    # -- heartbeat ----------------------------------------------------------------------------
    def _heard_from(self, job_id: int, now: float) -> None:
        last = self._last_seen.get(job_id)
        if job_id in self._longest_gap and last is not None:
            self._longest_gap[job_id] = max(self._longest_gap[job_id], now - last)
        elif last is not None:
            self._longest_gap[job_id] = 0.0  # the first message: the start-up wait is not a gap
        self._last_seen[job_id] = now

    def _check_heartbeats(self) -> None:
        """A running job whose worker has been silent for ``heartbeat_s`` and for ``HEARTBEAT_FACTOR``
        times its longest gap so far (a slow iteration is not a hung one) is presumed stuck (a
        SIGSTOPped or hung worker): the executor abandons it and the job resumes elsewhere."""
        now = time.monotonic()
        for job_id in list(self._running):
            last = self._last_seen.get(job_id)
            if last is None or job_id in self._abandoned:
                continue
            if job_id in self._longest_gap:
                allowed = max(self.heartbeat_s, HEARTBEAT_FACTOR * self._longest_gap[job_id])
            else:  # nothing heard yet: a fresh worker may still be importing and loading the kernel
                allowed = self.heartbeat_s + STARTUP_GRACE_S
            if job_id in self._finishing:  # tuning done: the silent evaluation flights and analysis run
                allowed += STARTUP_GRACE_S
            if now - last > allowed:
                log.warning("job %d: no word from its worker for %.0f s; abandoning that worker", job_id, now - last)
                self._abandoned.add(job_id)
                abandon = getattr(self.executor, "abandon", None)
                if abandon is None:  # this executor cannot end a worker: resuming elsewhere would run it twice
                    log.warning("job %d: %s cannot abandon a worker; waiting", job_id, type(self.executor).__name__)
                elif not abandon(job_id):  # no worker holds it any more: it is dead already
                    self._handle([Died(job_id, None)])

    def _forget(self, job_id: int) -> None:
        self._running.discard(job_id)
        self._iterations.pop(job_id, None)
        self._last_seen.pop(job_id, None)
        self._longest_gap.pop(job_id, None)
        self._abandoned.discard(job_id)
        self._finishing.discard(job_id)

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
        self._issued("jobs", [data["id"]])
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
        self._issued("experiments", [out["id"]])
        self._issued("jobs", [d["id"] for d in out["jobs"]])
        for data in out["jobs"]:
            self.events.publish("job", data)
        return out

    def _issued(self, table: str, ids: list[int]) -> None:
        if self.ids is not None:
            self.ids.issued(table, ids)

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
        self._issued("jobs", [data["id"]])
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
