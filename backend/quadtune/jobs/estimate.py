"""Time estimates before submitting (the dashboard's form, docs/dashboard.md): the kernel's speed as
measured on this service's own finished jobs × what a new job would simulate.

A job's wall time is modelled as ``overhead_s + flight_seconds / flight_seconds_per_s``:
``flight_seconds`` is what its tuning loop may simulate (``jobs.config.flight_seconds``: population ×
iterations × scenario durations × wind settings, an upper bound, since early abandoning stops
diverging flights sooner), the speed is the median over recent succeeded jobs of their flight-seconds
per second of tuning loop (``tuning_s``), and the overhead is their median wall time beyond the loop
(start-up, the evaluation flights, the stability analysis). Only jobs of at least
``MIN_FLIGHT_SECONDS`` time the kernel: a worker's first job also pays numba's compilation (tens of
seconds) inside its loop, which made a 400-flight-second job read as 8 flight-seconds per second
against ~100,000 for a paper-scale one. The others count towards the overhead; with none yet the defaults
(``defaults.FLIGHT_SECONDS_PER_S``, ``defaults.JOB_OVERHEAD_S``) stand in. The service runs
``workers`` jobs at once, so a batch of n similar jobs takes about ⌈n / workers⌉ job times.
"""

from __future__ import annotations

import statistics
from dataclasses import asdict, dataclass

from sqlalchemy import select
from sqlalchemy.orm import Session

from quadtune import defaults
from quadtune.jobs.config import flight_seconds
from quadtune.store.models import Job
from quadtune.store.serialize import wall_s
from quadtune.store.status import JobStatus

RECENT_JOBS = 50  # the newest succeeded jobs the speed is measured on
MIN_TUNING_S = 1.0
MIN_FLIGHT_SECONDS = 50_000.0  # a tenth of a 200 × 300 step run


@dataclass(frozen=True)
class Speed:
    """The measured (or default) speed of this service, for ``GET /api/estimate``."""

    flight_seconds_per_s: float
    overhead_s: float
    workers: int
    measured_jobs: int  # jobs the speed was measured on (0: the defaults)
    source: str  # "measured" or "default"

    def job_seconds(self, flight_s: float) -> float:
        return self.overhead_s + flight_s / self.flight_seconds_per_s

    def to_dict(self) -> dict:
        return asdict(self)


def measured_speed(s: Session, workers: int) -> Speed:
    jobs = list(s.scalars(select(Job).where(Job.status == JobStatus.SUCCEEDED, Job.started_at.is_not(None),
                                            Job.finished_at.is_not(None))
                          .order_by(Job.id.desc()).limit(RECENT_JOBS)))
    timed = [j for j in jobs
             if (j.elapsed_s or 0.0) >= MIN_TUNING_S and (_flight_seconds(j) or 0.0) >= MIN_FLIGHT_SECONDS]
    overheads = [max(0.0, wall_s(j) - (j.elapsed_s or 0.0)) for j in jobs]
    overhead = statistics.median(overheads) if overheads else defaults.JOB_OVERHEAD_S
    if not timed:
        return Speed(defaults.FLIGHT_SECONDS_PER_S, overhead, workers, 0, "default")
    rate = statistics.median((_flight_seconds(j) or 0.0) / j.elapsed_s for j in timed)
    return Speed(rate, overhead, workers, len(timed), "measured")


def _flight_seconds(job: Job) -> float | None:
    """The job's tuning budget in flight-seconds, or None for a config this version cannot read."""
    try:
        return flight_seconds(job.config)
    except (KeyError, TypeError, ValueError):
        return None
