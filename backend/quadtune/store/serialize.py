"""Rows → the JSON shapes of docs/api.md (one place, shared by the API, exports and SSE)."""

from __future__ import annotations

from datetime import UTC, datetime

from quadtune.store.models import ConvergenceRow, Experiment, Job, Result
from quadtune.store.status import JobStatus


def iso(dt: datetime | None) -> str | None:
    if dt is None:
        return None
    if dt.tzinfo is None:  # SQLite hands naive datetimes back; we only ever store UTC
        dt = dt.replace(tzinfo=UTC)
    return dt.isoformat()


def eta_s(job: Job) -> float | None:
    """Remaining time of a running job, from its mean time per completed iteration."""
    if job.status != JobStatus.RUNNING or job.iteration <= 0 or job.elapsed_s <= 0:
        return None
    return float(job.elapsed_s / job.iteration * max(job.iterations - job.iteration, 0))


def _aware(dt: datetime) -> datetime:
    return dt.replace(tzinfo=UTC) if dt.tzinfo is None else dt


def wall_s(job: Job, now: datetime | None = None) -> float:
    """A job's wall time: from its first start to its end (to now while it runs), so worker start-up,
    compilation, the evaluation flights and the analyses count, not only the tuning loop
    (``tuning_s``); 0 before it started. A job resumed after a restart counts the time between."""
    if job.started_at is None:
        return 0.0
    end = job.finished_at if job.finished_at is not None else (now or datetime.now(UTC))
    if job.finished_at is None and job.status != JobStatus.RUNNING:
        return float(job.elapsed_s or 0.0)  # queued again (a restart): no running clock
    return max(0.0, (_aware(end) - _aware(job.started_at)).total_seconds())


def job_to_dict(job: Job, result: Result | None) -> dict:
    return {
        "id": job.id,
        "experiment_id": job.experiment_id,
        "label": job.label,
        "tags": list(job.tags or []),
        "notes": job.notes or "",
        "status": job.status,
        "algorithm": job.algorithm,
        "scenario": job.scenario,
        "scenarios": job.scenarios,
        "population": job.population,
        "iterations": job.iterations,
        "seed": job.seed,
        "wind_seeds": job.wind_seeds,
        "alpha": job.alpha,
        "duration": job.duration,
        "hyper": job.hyper,
        "lower": job.lower,
        "upper": job.upper,
        "created_at": iso(job.created_at),
        "started_at": iso(job.started_at),
        "finished_at": iso(job.finished_at),
        "iteration": job.iteration,
        "evaluations": job.evaluations,
        "elapsed_s": wall_s(job),
        "tuning_s": job.elapsed_s,
        "steps_simulated": job.steps_simulated,
        "eta_s": eta_s(job),
        "best_cost": result.best_cost if result is not None else job.best_cost,
        "gains": result.gains if result is not None else None,
        "error": job.error,
        "code_version": job.code_version,
        "engine_version": job.engine_version if job.engine_version is not None else 1,
        "attempts": job.attempts,
        "config": job.config,
    }


CONVERGENCE_FIELDS = ("iteration", "best_cost", "mean_cost", "evaluations", "elapsed_s")


def convergence_to_dict(row: ConvergenceRow) -> dict:
    return {name: getattr(row, name) for name in CONVERGENCE_FIELDS}


def experiment_to_dict(exp: Experiment, job_ids: list[int], status_counts: dict[str, int]) -> dict:
    return {
        "id": exp.id,
        "name": exp.name,
        "preset": exp.preset,
        "notes": exp.notes or "",
        "created_at": iso(exp.created_at),
        "config": exp.config,
        "job_ids": job_ids,
        "status_counts": status_counts,
    }
