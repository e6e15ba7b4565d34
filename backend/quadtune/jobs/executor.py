"""Where jobs execute: the ``Executor`` interface and the local worker-process pool.

The manager (service process) hands an executor ``Task``s and reads back the messages of
``quadtune.jobs.messages`` (the runner's, and the pool's own ``Ready``/``Idle``/``Died``); it
never cares where a task runs. ``DaskExecutor``
(``quadtune.jobs.dask_executor``) implements the same methods on a Dask cluster: ``submit`` is
``client.submit`` of the same ``run_job``, a ``distributed.Queue`` carries the messages back and a
``distributed.Variable`` the stop requests. Workers never touch the database.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
import queue
import signal
import time
from dataclasses import dataclass
from typing import Any, Protocol

from quadtune.jobs.messages import Died, Idle, Message, Ready, StopReason


@dataclass
class Task:
    job_id: int
    config: dict
    state: dict | None


class Executor(Protocol):
    def start(self) -> None: ...

    def free_slots(self) -> int: ...

    def submit(self, task: Task) -> None: ...

    def stop_job(self, job_id: int, reason: StopReason) -> bool: ...

    def messages(self, timeout: float) -> list[Message]: ...

    def shutdown(self) -> None: ...

    def info(self) -> dict: ...

    # Optional: ``abandon(job_id) -> bool`` gives up on a job's worker that no longer reports (the
    # manager's heartbeat found it silent) and ends it, so that ``messages`` reports
    # ``Died(job_id, ...)`` and the job resumes elsewhere. Both executors here have it (the local
    # pool SIGKILLs the process; ``DaskExecutor`` cancels the task and restarts the worker through
    # its nanny); without it the manager only logs.


# Once a message is there, ``messages`` goes on gathering for this long: the manager stores a batch
# in one transaction per job, and a transaction per message (one progress row per iteration of
# every running job) cost more CPU than the short jobs of a paper protocol can spare. Progress
# shows up at most this much later.
GATHER_S = 0.1


def make_executor(workers: int, checkpoint_every_s: float = 2.0, dask_scheduler: str | None = None) -> Executor:
    """The local pool of ``workers`` processes, or the Dask cluster at ``dask_scheduler``."""
    if dask_scheduler:
        from quadtune.jobs.dask_executor import DaskExecutor

        return DaskExecutor(dask_scheduler, checkpoint_every_s)
    return LocalProcessExecutor(workers, checkpoint_every_s)


def _worker_main(index: int, inbox, outbox, stop_flag, parent_pid: int, threads: int, ckpt_s: float) -> None:
    """A worker process: run tasks from ``inbox`` one at a time, forever."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the whole group: the service decides

    def _on_term(_sig, _frame):  # a stray SIGTERM stops the current job gracefully (checkpoint first)
        stop_flag.value = StopReason.SHUTDOWN

    signal.signal(signal.SIGTERM, _on_term)
    import numba

    from quadtune.jobs.runner import run_job

    with contextlib.suppress(ValueError):
        numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))

    def orphaned() -> bool:
        return os.getppid() != parent_pid

    def stop_requested() -> int:
        if orphaned():  # the service died (SIGKILL): leave now; the restart resumes from the checkpoint
            os._exit(3)
        return int(stop_flag.value)

    outbox.put(Ready(index, os.getpid()))
    while True:
        try:
            task = inbox.get(timeout=1.0)
        except queue.Empty:
            if orphaned():
                os._exit(3)
            continue
        if task is None:  # the pool's shutdown: every message of the last job has been read
            _exit_now(outbox)
        run_job(task.job_id, task.config, task.state, outbox.put, stop_requested, ckpt_s)
        outbox.put(Idle(index, task.job_id))


def _exit_now(outbox) -> None:
    """End a worker at the pool's shutdown without the interpreter's teardown: a spawned worker
    exits through ``sys.exit``, and freeing numba's, scipy's and the package's modules one by one
    took ~1 s, which the service's graceful stop waited for (``shutdown`` joins its workers).
    The outbox is flushed first; nothing else of the worker outlives it (the store is the
    service's, and numba writes its cache when it compiles)."""
    outbox.close()
    outbox.join_thread()
    os._exit(0)


def _drain(q, limit: int | None) -> list[Message]:
    """What a worker's outbox holds now (at most ``limit``); a message cut off by its writer's death
    ends the drain."""
    out: list[Message] = []
    while limit is None or len(out) < limit:
        try:
            out.append(q.get_nowait())
        except queue.Empty:
            break
        except Exception:  # a torn message from a killed writer
            break
    return out


@dataclass
class _Slot:
    process: mp.process.BaseProcess
    inbox: Any  # a multiprocessing Queue of Task | None
    stop_flag: Any  # a shared multiprocessing Value("i"): the StopReason
    outbox: Any  # its own Queue: a worker SIGKILLed inside ``put`` dies holding that queue's write lock
    job_id: int | None = None


class LocalProcessExecutor:
    """``workers`` long-lived processes (spawned: no inherited threads or sockets), one job each."""

    kind = "local"

    def __init__(self, workers: int, checkpoint_every_s: float = 2.0):
        self.workers = max(1, int(workers))
        self.checkpoint_every_s = checkpoint_every_s
        self._ctx = mp.get_context("spawn")
        self._slots: list[_Slot] = []
        self._threads = max(1, (os.cpu_count() or 1) // self.workers)
        self._closing = False

    def _spawn(self, index: int) -> _Slot:
        inbox, outbox = self._ctx.Queue(), self._ctx.Queue()
        flag = self._ctx.Value("i", StopReason.NONE, lock=False)
        proc = self._ctx.Process(
            target=_worker_main, name=f"quadtune-worker-{index}", daemon=True,
            args=(index, inbox, outbox, flag, os.getpid(), self._threads, self.checkpoint_every_s),
        )
        proc.start()
        return _Slot(proc, inbox, flag, outbox)

    def start(self) -> None:
        self._slots = [self._spawn(i) for i in range(self.workers)]

    def free_slots(self) -> int:
        return sum(1 for s in self._slots if s.job_id is None and s.process.is_alive())

    def submit(self, task: Task) -> None:
        for slot in self._slots:
            if slot.job_id is None and slot.process.is_alive():
                slot.stop_flag.value = StopReason.NONE
                slot.job_id = task.job_id
                slot.inbox.put(task)
                return
        raise RuntimeError("no free worker")

    def stop_job(self, job_id: int, reason: StopReason) -> bool:
        for slot in self._slots:
            if slot.job_id == job_id:
                slot.stop_flag.value = reason
                return True
        return False

    def messages(self, timeout: float) -> list[Message]:
        """Runner messages, and the pool's own ``Ready``/``Idle``/``Died``."""
        out: list[Message] = []
        now = time.monotonic()
        deadline = now + timeout
        while True:
            for slot in self._slots:
                out.extend(_drain(slot.outbox, 500))
            if out and deadline > now + GATHER_S:  # the first message: gather a batch behind it
                deadline = now + GATHER_S
            if now >= deadline:
                break
            time.sleep(0.01)
            now = time.monotonic()
        died = self._reap()
        for msg in out:
            if isinstance(msg, Idle) and msg.worker < len(self._slots):
                self._slots[msg.worker].job_id = None
        ended = {m.job_id for m in out if isinstance(m, Idle)}
        out.extend(m for m in died if not isinstance(m, Died) or m.job_id not in ended)
        return out

    def abandon(self, job_id: int) -> bool:
        """SIGKILL the worker running ``job_id`` (a stopped or hung process cannot checkpoint); the
        next ``messages`` reaps it and reports ``Died``."""
        for slot in self._slots:
            if slot.job_id == job_id and slot.process.is_alive():
                slot.process.kill()
                return True
        return False

    def _reap(self) -> list[Message]:
        """Replace dead workers; a job that was on one is reported ``Died``."""
        died: list[Message] = []
        if self._closing:
            return died
        for i, slot in enumerate(self._slots):
            if not slot.process.is_alive():
                last = _drain(slot.outbox, None)  # what it sent before dying comes before its Died
                died.extend(last)
                if slot.job_id is not None and not any(isinstance(m, Idle) for m in last):
                    died.append(Died(slot.job_id, slot.process.exitcode))
                for q in (slot.inbox, slot.outbox):
                    with contextlib.suppress(Exception):
                        q.close()
                self._slots[i] = self._spawn(i)
        return died

    def info(self) -> dict:
        """For ``/api/info``: which executor, and how many workers and kernel threads it has."""
        return {"executor": self.kind, "scheduler": None, "connected": True, "workers": self.workers,
                "threads": self.workers * self._threads}

    def shutdown(self) -> None:
        self._closing = True
        for slot in self._slots:
            with contextlib.suppress(Exception):
                slot.inbox.put(None)
        for slot in self._slots:
            slot.process.join(timeout=5)
            if slot.process.is_alive():
                slot.process.kill()
                slot.process.join(timeout=5)
            with contextlib.suppress(Exception):
                slot.inbox.close()
            with contextlib.suppress(Exception):
                slot.outbox.close()
        self._slots = []
