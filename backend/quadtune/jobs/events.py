"""A small publish/subscribe hub: the manager's threads publish, SSE responses (asyncio) consume."""

from __future__ import annotations

import asyncio
import contextlib
import threading
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum

SUBSCRIBER_BACKLOG = 2000  # a client that falls this far behind loses events rather than memory
CLOSED = "closed"  # the kind ``close`` sends: not an event, the end of a subscriber's stream


class EventKind(StrEnum):
    """Every kind of event the service publishes (``event:`` of /api/events; docs/api.md "Live
    progress"): ``publish`` refuses any other, so the documented list is the whole list."""

    JOB = "job"  # a job object: created, its status changed, annotated, or finished with its result
    PROGRESS = "progress"  # a running job completed an iteration
    DELETED = "deleted"  # {"job_id"}: a job (alone or with its experiment) was deleted
    ROBUSTNESS = "robustness"  # {"job_id", "analysis"}: a robustness study was queued, started or ended
    CROSSCHECK = "crosscheck"  # {"job_id", "analysis"}: a RotorPy cross-check was queued, started or ended


@dataclass
class _Subscriber:
    loop: asyncio.AbstractEventLoop
    queue: asyncio.Queue
    job_id: int | None


class EventBus:
    def __init__(self) -> None:
        self._subs: list[_Subscriber] = []
        self._listeners: list[Callable[[str, dict], None]] = []
        self._lock = threading.Lock()

    def listen(self, fn: Callable[[str, dict], None]) -> None:
        """A plain callable called in the publishing thread for every event (the CLI's job driver
        waits on these; SSE clients use ``subscribe``)."""
        with self._lock:
            self._listeners.append(fn)

    def subscribe(self, job_id: int | None = None) -> _Subscriber:
        sub = _Subscriber(asyncio.get_running_loop(), asyncio.Queue(SUBSCRIBER_BACKLOG), job_id)
        with self._lock:
            self._subs.append(sub)
        return sub

    def unsubscribe(self, sub: _Subscriber) -> None:
        with self._lock:
            if sub in self._subs:
                self._subs.remove(sub)

    def publish(self, kind: str, data: dict) -> None:
        """Thread-safe: from any thread, to every subscriber's event loop. ``kind`` is an
        ``EventKind`` (or its value; anything else is a ValueError)."""
        kind = EventKind(kind)
        job_id = data.get("job_id", data.get("id"))
        with self._lock:
            subs = list(self._subs)
            listeners = list(self._listeners)
        for fn in listeners:
            fn(kind, data)
        for sub in subs:
            if sub.job_id is not None and sub.job_id != job_id:
                continue
            try:
                sub.loop.call_soon_threadsafe(_put, sub.queue, (kind, data))
            except RuntimeError:  # loop closed
                self.unsubscribe(sub)


    def close(self) -> None:
        """Thread-safe: end every subscriber's stream (the server is stopping). An SSE response only
        ends when its client leaves, so each one open would otherwise hold a graceful stop for
        uvicorn's whole ``timeout_graceful_shutdown``; the dashboards reconnect by themselves."""
        with self._lock:
            subs = list(self._subs)
        for sub in subs:
            with contextlib.suppress(RuntimeError):  # loop closed
                sub.loop.call_soon_threadsafe(_put_last, sub.queue, (CLOSED, {}))


def _put(q: asyncio.Queue, item) -> None:
    if not q.full():
        q.put_nowait(item)


def _put_last(q: asyncio.Queue, item) -> None:
    """``item`` at the end of ``q`` even when it is full (its oldest entry makes room)."""
    if q.full():
        q.get_nowait()
    q.put_nowait(item)
