"""A job's life cycle, as one enum (numba-free: the store, the API and the dashboard's metadata read it).

::

    queued ──claim──▶ running ──done──▶ succeeded
      ▲  │              │ ├──error / worker died──▶ failed
      │  └──cancel──────┤ └──cancel──▶ cancelled
      └────shutdown─────┘        (failed, cancelled ──retry──▶ a new queued job)

Transitions happen only in ``quadtune.store.repository``, guarded in SQL.
"""

from __future__ import annotations

from enum import StrEnum


class JobStatus(StrEnum):
    """Stored as its value in ``jobs.status`` (a string column: the schema does not change)."""

    QUEUED = "queued"
    RUNNING = "running"
    SUCCEEDED = "succeeded"
    FAILED = "failed"
    CANCELLED = "cancelled"


#: A job in one of these states will not change again (unless deleted).
FINISHED: frozenset[JobStatus] = frozenset({JobStatus.SUCCEEDED, JobStatus.FAILED, JobStatus.CANCELLED})
#: Waiting for or holding a worker.
ACTIVE: frozenset[JobStatus] = frozenset({JobStatus.QUEUED, JobStatus.RUNNING})
#: The states ``retry`` accepts.
RETRYABLE: frozenset[JobStatus] = frozenset({JobStatus.FAILED, JobStatus.CANCELLED})
