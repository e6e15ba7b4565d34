"""A small publish/subscribe hub: the manager's threads publish, SSE responses (asyncio) consume.

One broadcaster: an event is encoded once (``Event.frame``, on first use) however many streams
are open, and streams hold no database connection or thread — only a bounded queue each.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import math
import threading
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum
from functools import cached_property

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


def _finite(value):
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    return value


def sse_json(data) -> str:
    """Strict JSON for an event's data: a non-finite number (a diverged mean cost) becomes ``null``,
    never the bare ``NaN`` that ``JSON.parse`` rejects."""
    return json.dumps(_finite(data), allow_nan=False)


class Event:
    """One published event, shared by every subscriber's queue."""

    def __init__(self, kind: str, data: dict):
        self.kind = kind
        self.data = data

    @cached_property
    def frame(self) -> str:
        """The server-sent-events frame, encoded by the first stream that sends it."""
        return f"event: {self.kind}\ndata: {sse_json(self.data)}\n\n"

    def __iter__(self):  # ``kind, data = event`` as the queues' tuples were
        return iter((self.kind, self.data))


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
        event = Event(kind, data)
        for sub in subs:
            if sub.job_id is not None and sub.job_id != job_id:
                continue
            try:
                sub.loop.call_soon_threadsafe(_put, sub.queue, event)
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
                sub.loop.call_soon_threadsafe(_put_last, sub.queue, Event(CLOSED, {}))


def _put(q: asyncio.Queue, item) -> None:
    if not q.full():
        q.put_nowait(item)


def _put_last(q: asyncio.Queue, item) -> None:
    """``item`` at the end of ``q`` even when it is full (its oldest entry makes room)."""
    if q.full():
        q.get_nowait()
    q.put_nowait(item)
