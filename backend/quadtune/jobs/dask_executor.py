"""Run jobs as tasks on a Dask distributed cluster (``quadtune serve --dask-scheduler tcp://HOST:8786``).

The same ``Executor`` contract as the local pool, and the same worker-side ``run_job``:

- ``submit`` → ``client.submit(run_dask_task, ...)``; a task runs one job on a plain
  ``dask worker`` process (started with Dask's own CLI where quadtune is installed).
- The worker never touches the database. Its messages (progress rows, checkpoints, the result) go
  into one ``distributed.Queue`` per executor; ``messages`` drains it in the service, whose manager
  stays the only writer.
- Cancel and graceful shutdown reach the worker through a ``distributed.Variable`` per job that the
  task polls (at most every ``STOP_POLL_S``).
- **A worker that dies** (SIGKILL of the worker and its nanny): the scheduler reschedules the task on
  another worker (up to Dask's ``allowed-failures``; past that ``KilledWorker`` is reported as
  ``Died``, like a dead local worker). The task resumes from the job's newest
  checkpoint, which the worker also keeps in a per-job ``Variable`` on the scheduler; iterations
  after it are replayed and give the very same rows (the store keeps one row per iteration), so the
  job ends with exactly the gains and cost of an uninterrupted run.
- **A worker that goes silent** (SIGSTOPped, hung): the manager's heartbeat calls ``abandon``. The
  task is cancelled on the scheduler, the worker is restarted through its nanny (killed and
  replaced; without a nanny the scheduler just drops it) and the job is reported ``Died``: the
  manager resumes it from its stored checkpoint as a new attempt (a new task key), bounded by
  ``max_attempts``. Every message carries its attempt's key, and a message from an attempt that
  is no longer the job's current one (a worker that wakes up late) is dropped: the service stays
  the only writer, and only of the current attempt.
- **The scheduler goes away**: Dask cancels the client's futures; every job that was running is
  reported ``stopped``/``shutdown`` (the manager puts it back in the queue with its stored
  checkpoint), ``free_slots`` is 0, ``info()`` says ``connected: false``, and the executor tries to
  reconnect every ``RECONNECT_S``; queued jobs start again once the scheduler is back.
"""

from __future__ import annotations

import contextlib
import logging
import os
import threading
import time
import uuid
from dataclasses import dataclass
from typing import Any

from quadtune.errors import ConfigError
from quadtune.jobs.executor import Task
from quadtune.jobs.messages import Checkpoint, Died, Done, Failed, Message, Progress, RunnerMessage, Stopped, StopReason
from quadtune.rules import PORT_MAX

log = logging.getLogger("quadtune.jobs.dask")
ENV_SCHEDULER = "QUADTUNE_DASK_SCHEDULER"
ENV_SPLIT = "QUADTUNE_DASK_SPLIT"  # force the population split of every job (1: never); unset: the rule
STOP_POLL_S = 0.25  # how often a task asks the scheduler whether it should stop
FLUSH_S = 0.2  # progress rows are sent in batches at most this old (checkpoints and results at once)
CONNECT_TIMEOUT_S = 5.0
RECONNECT_S = 2.0
RESTART_S = 30.0  # how long an abandoned worker's restart (nanny kill, then a fresh worker) may take
TERMINAL = (Done, Stopped, Failed)


def check_scheduler_address(address: str) -> str:
    """``address`` when distributed can read it as ``[scheme://]HOST:PORT``, else a ``ConfigError``
    naming it. An unreachable scheduler is a condition the executor waits out; an address that
    cannot be parsed is the user's mistake, and ``Client`` raised it from inside the service's
    start-up (a traceback, then another from the half-made client's ``__del__``)."""
    from distributed.comm.addressing import parse_address, parse_host_port

    try:
        scheme, location = parse_address(address)
        if scheme != "inproc":
            host, port = parse_host_port(location)
            if not host or not 1 <= int(port) <= PORT_MAX:
                raise ValueError(f"expected a host name and a port in 1..{PORT_MAX}")
    except (ValueError, TypeError) as exc:
        raise ConfigError(f"Dask scheduler address {address!r} is not usable: {exc} "
                          "(expected tcp://HOST:PORT, e.g. tcp://127.0.0.1:8786)") from None
    return address


def _names(prefix: str, job_id: int, attempt: str) -> tuple[str, str]:
    """The stop and checkpoint Variables of one attempt at a job (an abandoned attempt's cannot
    touch its successor's)."""
    return f"{prefix}-stop-{job_id}-{attempt}", f"{prefix}-ckpt-{job_id}-{attempt}"


def run_dask_task(task: Task, queue_name: str, prefix: str, checkpoint_every_s: float,
                  split: int | None = None, attempt: str = "") -> int:
    """The task body on a Dask worker: ``run_job`` with a Queue as ``emit`` and a Variable as the
    stop flag; resumes from the newest checkpoint this attempt left on the cluster (a rescheduled
    task). Each message goes out as ``(attempt, message)``: the executor drops those of an attempt
    it has abandoned.

    ``split``: cut each iteration's population into this many chunk tasks (None: by the rule of
    ``dask_split.split_chunks`` on the cluster's threads; 1: never)."""
    import json

    from distributed import Queue, Variable, get_worker

    from quadtune.jobs.runner import run_job

    worker = get_worker()
    workers = worker.client.scheduler_info(n_workers=-1)["workers"]  # one round trip for both uses
    _limit_numba_threads(worker.address, workers)
    stop_name, ckpt_name = _names(prefix, task.job_id, attempt)
    queue, stop_var, ckpt_var = Queue(queue_name), Variable(stop_name), Variable(ckpt_name)
    state = task.state
    with contextlib.suppress(Exception):  # "" (set at submission): no newer checkpoint than the dispatch's
        saved = ckpt_var.get(timeout=10)
        if saved:
            state = json.loads(saved)
            log.warning("quadtune job %d resumed on %s from its checkpoint at iteration %d", task.job_id,
                        get_worker().address, int(state.get("iteration", 0)))
    pending: list[RunnerMessage] = []
    last_flush = time.monotonic()

    def flush() -> None:
        nonlocal last_flush
        for msg in pending:
            queue.put((attempt, msg))
        pending.clear()
        last_flush = time.monotonic()

    def emit(msg: RunnerMessage) -> None:
        if isinstance(msg, Checkpoint):
            # the rows it covers go out first, then it is kept on the scheduler (a task rescheduled
            # after this resumes here), then it goes to the service: a kill between any two steps
            # loses no row — at worst iterations are replayed and give the same rows again
            flush()
            ckpt_var.set(msg.state_json)
        pending.append(msg)
        if not isinstance(msg, Progress) or time.monotonic() - last_flush >= FLUSH_S:
            flush()

    last_poll, reason = 0.0, StopReason.NONE

    def stop_requested() -> int:
        nonlocal last_poll, reason
        now = time.monotonic()
        if not reason and now - last_poll >= STOP_POLL_S:
            last_poll = now
            with contextlib.suppress(Exception):
                reason = StopReason(int(stop_var.get(timeout=5) or StopReason.NONE))
        return reason

    from quadtune.jobs import dask_split

    chunks = split
    if chunks is None:
        threads = sum(int(w["nthreads"]) for w in workers.values())
        chunks = dask_split.split_chunks(task.config, threads)
    evaluate = dask_split.split_evaluator(task.config, chunks) if chunks > 1 else None
    if evaluate is not None:
        log.warning("quadtune job %d: populations split into %d chunk tasks", task.job_id, chunks)
    run_job(task.job_id, task.config, state, emit, stop_requested, checkpoint_every_s, evaluate=evaluate)
    flush()
    return task.job_id


def _limit_numba_threads(address: str, workers: dict) -> None:
    """Each of a host's Dask worker threads gets an equal share of its cores for numba's kernels."""
    import numba

    cores = os.cpu_count() or 1
    host = address.rsplit(":", 1)[0]
    threads_here = sum(int(w["nthreads"]) for a, w in workers.items() if a.rsplit(":", 1)[0] == host) or 1
    with contextlib.suppress(ValueError):
        numba.set_num_threads(max(1, min(cores // threads_here, numba.config.NUMBA_NUM_THREADS)))


def _forgetter(prefix: str):
    """A function for ``run_on_scheduler`` that drops this executor's message Queue and Variables
    (``prefix``...) from the scheduler. A Queue lives as long as one handle to it is open, and each
    task opens one (an abandoned or killed task never closes it); an abandoned attempt may also
    write its Variables again after they were deleted. Defined inside a function so that it travels
    by value: the scheduler need not have quadtune installed."""

    async def forget(dask_scheduler=None) -> None:
        queues, variables = dask_scheduler.extensions["queues"], dask_scheduler.extensions["variables"]
        for name in [n for n in queues.queues if n.startswith(prefix)]:
            while name in queues.queues:
                queues.release(name=name)
        for name in [n for n in variables.variables if n.startswith(prefix)]:
            await variables.delete(name=name)

    return forget


@dataclass
class _Running:
    future: Any  # a distributed.Future
    attempt: str  # its task key: the tag on this attempt's messages
    stop_name: str
    ckpt_name: str
    finished: bool = False  # its terminal message has arrived


class DaskExecutor:
    """Jobs as tasks on the Dask cluster at ``address``; one job per worker thread."""

    kind = "dask"

    def __init__(self, address: str, checkpoint_every_s: float = 2.0, split: int | None = None):
        self.address = check_scheduler_address(address)
        self.checkpoint_every_s = checkpoint_every_s
        env_split = os.environ.get(ENV_SPLIT)
        self.split = split if split is not None else (int(env_split) if env_split else None)
        self._prefix = f"quadtune-{uuid.uuid4().hex[:12]}"
        self._queue_name = f"{self._prefix}-messages"
        self._client: Any = None  # a distributed.Client once started
        self._queue: Any = None  # its distributed.Queue of runner messages
        self._running: dict[int, _Running] = {}
        self._abandoned: list[int] = []  # jobs given up by ``abandon``: the next ``messages`` reports them Died
        self._retiring: dict[str, float] = {}  # abandoned worker address → until when its threads do not count
        self._lock = threading.Lock()
        self._last_try = 0.0
        self._closing = False

    # -- connection -------------------------------------------------------------------------
    def _connect(self) -> bool:
        from distributed import Client, Queue

        self._last_try = time.monotonic()
        try:
            client = Client(self.address, timeout=CONNECT_TIMEOUT_S, set_as_default=False)
        except (OSError, TimeoutError) as exc:
            log.warning("Dask scheduler %s unreachable: %s", self.address, exc)
            return False
        self._client = client
        self._queue = Queue(self._queue_name, client=client)
        log.info("connected to the Dask scheduler %s", self.address)
        return True

    def connected(self) -> bool:
        return self._client is not None and self._client.status == "running"

    def _drop_client(self) -> None:
        client, self._client, self._queue = self._client, None, None
        if client is not None:
            with contextlib.suppress(Exception):
                client.close(timeout=2)

    def start(self) -> None:
        if not self._connect():
            log.warning("starting without the Dask cluster: jobs wait in the queue until it answers")

    # -- the Executor contract --------------------------------------------------------------
    def _threads(self) -> tuple[int, int]:
        if not self.connected():
            return 0, 0
        try:
            workers = self._client.scheduler_info(n_workers=-1)["workers"]
        except Exception:  # a dropping connection reads as no workers
            return 0, 0
        now = time.monotonic()
        self._retiring = {a: t for a, t in self._retiring.items() if a in workers and t > now}
        live = [w for a, w in workers.items() if a not in self._retiring]  # an abandoned one is on its way out
        return len(live), sum(int(w.get("nthreads", 1)) for w in live)

    def free_slots(self) -> int:
        if self._closing or not self.connected():
            return 0
        return max(0, self._threads()[1] - len(self._running))

    def submit(self, task: Task) -> None:
        from distributed import Variable

        attempt = uuid.uuid4().hex[:8]
        stop_name, ckpt_name = _names(self._prefix, task.job_id, attempt)
        Variable(stop_name, client=self._client).set(int(StopReason.NONE))
        # set, not deleted: reading an unset Variable waits for its timeout. "" = start from the
        # store's checkpoint that travels in the task
        Variable(ckpt_name, client=self._client).set("")
        future = self._client.submit(
            run_dask_task, task, self._queue_name, self._prefix, self.checkpoint_every_s, self.split, attempt,
            key=f"{self._prefix}-job-{task.job_id}-{attempt}", pure=False,
        )
        self._running[task.job_id] = _Running(future, attempt, stop_name, ckpt_name)

    def stop_job(self, job_id: int, reason: int) -> bool:
        from distributed import Variable

        run = self._running.get(job_id)
        if run is None or not self.connected():
            return False
        with contextlib.suppress(Exception):
            Variable(run.stop_name, client=self._client).set(int(reason))
        return True

    def messages(self, timeout: float) -> list[Message]:
        if self._client is None or self._client.status in ("closed", "closing", "connecting"):
            return self._disconnected(timeout)
        statuses = {job_id: run.future.status for job_id, run in self._running.items()}
        out: list[Message] = [Died(job_id, None) for job_id in self._abandoned]
        self._abandoned.clear()
        tagged: list[tuple[str, RunnerMessage]] = []
        try:
            tagged.append(self._queue.get(timeout=0 if out else timeout))
            tagged.extend(self._queue.get(batch=True))
        except TimeoutError:
            pass
        except Exception:  # the scheduler went away mid-call
            if not self.connected():
                return out + self._current(tagged) + self._disconnected(0)
            raise
        out.extend(self._current(tagged))
        for msg in out:
            if isinstance(msg, TERMINAL) and msg.job_id in self._running:
                self._running[msg.job_id].finished = True
        for job_id, status in statuses.items():
            run = self._running.get(job_id)
            if run is None:
                continue
            if run.finished and status in ("finished", "error", "cancelled", "lost"):
                self._release(job_id)
            elif status == "error":
                out.append(self._error_message(job_id, run.future))
                self._release(job_id)
            elif status in ("cancelled", "lost"):  # the scheduler forgot it: back to the queue
                out.append(Stopped(job_id, StopReason.SHUTDOWN))
                self._release(job_id)
            elif status == "finished":  # finished without a terminal message: should not happen
                out.append(Failed(job_id, "Dask task ended without a result"))
                self._release(job_id)
        return out

    def _current(self, tagged: list[tuple[str, RunnerMessage]]) -> list[Message]:
        """The messages of each job's current attempt; a late one from an abandoned attempt (or of
        a job no longer running here) is dropped."""
        out: list[Message] = []
        for attempt, msg in tagged:
            run = self._running.get(msg.job_id)
            if run is not None and run.attempt == attempt:
                out.append(msg)
            else:
                log.info("dropped a %s of job %d from an abandoned attempt", type(msg).__name__, msg.job_id)
        return out

    def abandon(self, job_id: int) -> bool:
        """Give up on the attempt at ``job_id`` whose worker has gone silent (the manager's
        heartbeat): cancel its task, restart that worker (its nanny kills the stopped process and
        starts a fresh one; the scheduler drops a worker without a nanny), and report the job
        ``Died`` in the next ``messages`` so that the manager resumes it from its checkpoint."""
        run = self._running.get(job_id)
        if run is None or not self.connected():
            return False
        address = self._worker_of(run.future.key)
        self.stop_job(job_id, StopReason.CANCEL)  # should it wake up before its kill, it stops at once
        with contextlib.suppress(Exception):
            self._client.cancel([run.future], force=True)
        self._running.pop(job_id)  # its Variables stay (a waking worker reads "cancel"); shutdown drops them
        self._abandoned.append(job_id)
        if address is not None:
            log.warning("job %d: abandoning its silent Dask worker %s (restarting it)", job_id, address)
            self._retiring[address] = time.monotonic() + RESTART_S
            threading.Thread(target=self._restart_worker, args=(address,), name="quadtune-dask-restart",
                             daemon=True).start()
        return True

    def _worker_of(self, key: str) -> str | None:
        """The address of the worker processing task ``key`` (None when none is)."""
        with contextlib.suppress(Exception):
            for address, keys in self._client.processing().items():
                if key in keys:
                    return str(address)
        return None

    def _restart_worker(self, address: str) -> None:
        """In a thread: the nanny's kill takes seconds and the manager's loop must not wait for it."""
        client = self._client
        if client is None:
            return
        try:
            client.restart_workers([address], timeout=RESTART_S, raise_for_error=False)
        except Exception as exc:  # the scheduler may drop it anyway; nothing to undo
            (log.info if self._closing else log.warning)("restarting the Dask worker %s failed: %s", address, exc)

    def _disconnected(self, timeout: float) -> list[Message]:
        """Every running job back to the queue; try to reconnect now and then."""
        out: list[Message] = [Stopped(job_id, StopReason.SHUTDOWN) for job_id in list(self._running)]
        out += [Died(job_id, None) for job_id in self._abandoned]
        self._running.clear()
        self._abandoned.clear()
        if self._closing:
            return out
        if time.monotonic() - self._last_try >= RECONNECT_S:
            self._drop_client()
            if self._connect():
                return out
        time.sleep(min(timeout, 0.5))
        return out

    @staticmethod
    def _error_message(job_id: int, future) -> Message:
        """``KilledWorker`` (the workers running it kept dying, past Dask's ``allowed-failures``) is a
        ``Died`` like a local worker's death, so the manager's one rule for dead workers applies;
        anything else (the task could not even start) is ``Failed``."""
        from distributed import KilledWorker

        try:
            exc = future.exception(timeout=1)
        except Exception as e:
            exc = e
        if isinstance(exc, KilledWorker):
            return Died(job_id, None)
        return Failed(job_id, f"Dask task failed: {type(exc).__name__}: {exc}")

    def _release(self, job_id: int) -> None:
        from distributed import Variable

        run = self._running.pop(job_id, None)
        if run is None or not self.connected():
            return
        with contextlib.suppress(Exception):
            run.future.release()
        for name in (run.stop_name, run.ckpt_name):
            with contextlib.suppress(Exception):
                Variable(name, client=self._client).delete()

    def shutdown(self) -> None:
        self._closing = True
        for job_id in list(self._running):
            self.stop_job(job_id, StopReason.SHUTDOWN)
        for job_id in list(self._running):
            with contextlib.suppress(Exception):
                self._running[job_id].future.cancel()
        self._running.clear()
        if self.connected():
            try:
                self._client.run_on_scheduler(_forgetter(self._prefix))
            except Exception as exc:  # a scheduler going away forgets them anyway
                log.info("could not clear this executor's Queue and Variables on the scheduler: %s", exc)
        self._drop_client()

    def info(self) -> dict:
        workers, threads = self._threads()
        return {"executor": self.kind, "scheduler": self.address, "connected": self.connected(),
                "workers": workers, "threads": threads}
