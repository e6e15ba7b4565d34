"""Queries and state transitions on the store. Every function takes a ``Session`` and does one short
unit of work; the caller commits (``with factory.begin() as s``).

State transitions are guarded in SQL (``UPDATE ... WHERE status = ...``) so that a cancel racing a
dispatch, or two dispatchers, can never both win.
"""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Iterable, Sequence
from datetime import timedelta
from enum import StrEnum
from typing import Any, cast

from sqlalchemy import CursorResult, case, delete, func, insert, select, update
from sqlalchemy.orm import Session

from quadtune.errors import NotFound
from quadtune.names import GAIN_NAMES, METRIC_FIELDS
from quadtune.store.models import (
    Analysis,
    Checkpoint,
    ConvergenceRow,
    EvaluationRow,
    Experiment,
    IdHighWater,
    Job,
    Result,
    TrajectoryRow,
    utcnow,
)
from quadtune.store.serialize import experiment_to_dict, iso, job_to_dict
from quadtune.store.status import ACTIVE, FINISHED, JobStatus
from quadtune.version import ENGINE_VERSION


def _rowcount(result: Any) -> int:
    """Rows an UPDATE matched (``CursorResult.rowcount``; ``Session.execute`` is typed as ``Result``)."""
    return int(cast(CursorResult, result).rowcount)


# -- jobs -------------------------------------------------------------------------------------


def next_id(s: Session, model: type[Job] | type[Experiment]) -> int:
    """A new id for ``model``'s table, above every id it has ever handed out (``IdHighWater``): a
    deleted job's or experiment's id is never given to another. One ``UPDATE … RETURNING``, so
    concurrent submissions (the API's worker threads) each get their own id: the first write of a
    transaction holds SQLite's write lock (a row lock elsewhere) until it commits."""
    name = model.__tablename__
    top = select(func.coalesce(func.max(model.id), 0)).scalar_subquery()  # rows added by other means
    higher = case((IdHighWater.last_id >= top, IdHighWater.last_id), else_=top)
    new = s.scalar(update(IdHighWater).where(IdHighWater.name == name)
                   .values(last_id=higher + 1).returning(IdHighWater.last_id))
    if new is None:  # a store whose revision 0006 row is missing (made from the models directly)
        new = (s.scalar(select(func.max(model.id))) or 0) + 1
        s.add(IdHighWater(name=name, last_id=new))
    return int(new)


def create_job(s: Session, config: dict, *, code_version: str, experiment_id: int | None = None,
               label: str = "", engine_version: int = ENGINE_VERSION) -> Job:
    """A queued job from a normalised config (see ``quadtune.jobs.config``), made by the engine
    ``engine_version`` (this code's, ``quadtune.version.ENGINE_VERSION``)."""
    job = Job(
        id=next_id(s, Job),
        experiment_id=experiment_id,
        label=label or f"{config['algorithm']} seed {config['seed']}",
        status=JobStatus.QUEUED,
        algorithm=config["algorithm"],
        scenario=_scenario_name(config["scenarios"][0]),
        scenarios=config["scenarios"],
        population=config["population"],
        iterations=config["iterations"],
        seed=config["seed"],
        wind_seeds=config["wind_seeds"],
        alpha=config["alpha"],
        duration=config["duration"],
        hyper=config["hyper"],
        lower=config["lower"],
        upper=config["upper"],
        config=config,
        code_version=code_version,
        engine_version=int(engine_version),
    )
    s.add(job)
    s.flush()
    return job


def _scenario_name(spec: dict | str) -> str:
    return spec if isinstance(spec, str) else str(spec.get("type"))


def get_job(s: Session, job_id: int) -> Job | None:
    return s.get(Job, job_id)


def require_experiment(s: Session, exp_id: int) -> Experiment:
    """The experiment, or ``NotFound`` (HTTP 404) naming it."""
    exp = s.get(Experiment, exp_id)
    if exp is None:
        raise NotFound(f"experiment {exp_id} not found")
    return exp


def require_jobs(s: Session, ids: Iterable[int]) -> None:
    """``NotFound`` (HTTP 404) naming every id of ``ids`` the store has no job of: a comparison or an
    export of ids that do not exist must say so, not answer about the others or with nothing."""
    wanted = list(dict.fromkeys(ids))
    known = set(s.scalars(select(Job.id).where(Job.id.in_(wanted)))) if wanted else set()
    missing = [i for i in wanted if i not in known]
    if missing:
        raise NotFound(f"job(s) {', '.join(map(str, missing))} not found")


def job_dict(s: Session, job: Job) -> dict:
    return job_to_dict(job, s.get(Result, job.id))


def jobs_dicts(s: Session, jobs: Sequence[Job]) -> list[dict]:
    ids = [j.id for j in jobs]
    results = {r.job_id: r for r in s.scalars(select(Result).where(Result.job_id.in_(ids)))} if ids else {}
    return [job_to_dict(j, results.get(j.id)) for j in jobs]


def list_jobs(s: Session, *, status: JobStatus | None = None, algorithm: str | None = None, scenario: str | None = None,
              experiment_id: int | None = None, ids: Iterable[int] | None = None, limit: int = 100,
              offset: int = 0, newest_first: bool = True, where: Any = None) -> tuple[list[Job], int]:
    """A page of jobs and how many match in all; ``where``: a further clause (``store.filters.job_filter``)."""
    q = select(Job)
    if where is not None:
        q = q.where(where)
    if status:
        q = q.where(Job.status == status)
    if algorithm:
        q = q.where(Job.algorithm == algorithm)
    if scenario:
        q = q.where(Job.scenario == scenario)
    if experiment_id is not None:
        q = q.where(Job.experiment_id == experiment_id)
    if ids is not None:
        q = q.where(Job.id.in_(list(ids)))
    total = s.scalar(select(func.count()).select_from(q.subquery())) or 0
    q = q.order_by(Job.id.desc() if newest_first else Job.id.asc()).limit(limit).offset(offset)
    return list(s.scalars(q)), int(total)


def claim_next(s: Session, owner: str | None = None, lease_s: float = 0.0) -> tuple[Job, dict | None] | None:
    """Mark the oldest queued job running under ``owner``'s lease (``lease_s`` from now) and return
    it with its checkpoint state (or None).

    On PostgreSQL the candidate row is locked ``FOR UPDATE SKIP LOCKED``, so servers sharing the
    database claim different jobs without waiting on each other; the conditional UPDATE makes the
    claim safe on any database. Convergence rows past the checkpoint are deleted, so a resumed run
    appends exactly the rows an uninterrupted one would have written — never duplicates."""
    skip_locked = s.get_bind().dialect.name == "postgresql"
    while True:
        q = select(Job.id).where(Job.status == JobStatus.QUEUED).order_by(Job.id).limit(1)
        job_id = s.scalar(q.with_for_update(skip_locked=True) if skip_locked else q)
        if job_id is None:
            return None
        expires = utcnow() + timedelta(seconds=lease_s) if owner else None
        claimed = _rowcount(s.execute(
            update(Job).where(Job.id == job_id, Job.status == JobStatus.QUEUED)
            .values(status=JobStatus.RUNNING, started_at=func.coalesce(Job.started_at, utcnow()),
                    attempts=Job.attempts + 1, error=None, lease_owner=owner, lease_expires=expires)
        ))
        if claimed:
            break
    ckpt = s.get(Checkpoint, job_id)
    done = ckpt.iteration if ckpt is not None else 0
    s.execute(delete(ConvergenceRow).where(ConvergenceRow.job_id == job_id, ConvergenceRow.iteration >= done))
    job = s.get(Job, job_id)
    assert job is not None  # claimed in this transaction
    s.refresh(job)
    if ckpt is None:
        job.iteration, job.evaluations, job.elapsed_s, job.best_cost = 0, 0, 0.0, None
        return job, None
    state = json.loads(ckpt.state)
    job.iteration = ckpt.iteration
    job.evaluations = int(state.get("nfev", 0))
    job.elapsed_s = float(state.get("elapsed_s", 0.0))
    return job, state


def requeue_running(s: Session, *, owner: str | None = None, expired_only: bool = False) -> list[int]:
    """Jobs left ``running`` go back to the queue (each resumes from its checkpoint when dispatched):
    all of them (one server per store: after a crash or restart), only ``owner``'s (its graceful
    stop), or only those whose lease has expired or that have none (``expired_only``: a server
    sharing the database takes over a dead peer's jobs, never a live one's)."""
    q = select(Job.id).where(Job.status == JobStatus.RUNNING)
    if owner is not None:
        q = q.where(Job.lease_owner == owner)
    if expired_only:
        q = q.where((Job.lease_expires.is_(None)) | (Job.lease_expires < utcnow()))
    ids = list(s.scalars(q.with_for_update(skip_locked=True) if s.get_bind().dialect.name == "postgresql" else q))
    if ids:
        s.execute(update(Job).where(Job.id.in_(ids), Job.status == JobStatus.RUNNING)
                  .values(status=JobStatus.QUEUED, lease_owner=None, lease_expires=None))
    return ids


def renew_leases(s: Session, owner: str, job_ids: Sequence[int], lease_s: float) -> None:
    """Extend ``owner``'s leases on its running ``job_ids`` to ``lease_s`` from now (the heartbeat)."""
    if job_ids:
        s.execute(update(Job).where(Job.id.in_(list(job_ids)), Job.lease_owner == owner)
                  .values(lease_expires=utcnow() + timedelta(seconds=lease_s)))


def record_progress(s: Session, job_id: int, rows: Sequence[dict]) -> None:
    """Store convergence rows (idempotent per iteration: a resumed job sends some again, the last
    one wins) and the job's running counters. One UPDATE, one DELETE and one multi-row INSERT
    instead of an ORM get and a merge per row: the manager writes this for every iteration of
    every running job (a 20-run paper protocol: 6,000 of them), and the ORM path cost ~3 ms each."""
    if not rows:
        return
    latest = {r["iteration"]: r for r in rows}
    last = rows[-1]
    updated = _rowcount(s.execute(update(Job).where(Job.id == job_id, Job.status == JobStatus.RUNNING).values(
        iteration=last["iteration"] + 1, evaluations=last["evaluations"], elapsed_s=last["elapsed_s"],
        best_cost=last["best_cost"])))
    if updated == 0:  # cancelled/deleted meanwhile: drop late rows
        return
    s.execute(delete(ConvergenceRow).where(ConvergenceRow.job_id == job_id, ConvergenceRow.iteration.in_(list(latest))))
    s.execute(insert(ConvergenceRow), [
        {"job_id": job_id, "iteration": r["iteration"], "best_cost": r["best_cost"], "mean_cost": r["mean_cost"],
         "evaluations": r["evaluations"], "elapsed_s": r["elapsed_s"]} for r in latest.values()])


def save_checkpoint(s: Session, job_id: int, iteration: int, state_json: str) -> None:
    job = s.get(Job, job_id)
    if job is None or job.status != JobStatus.RUNNING:
        return
    s.merge(Checkpoint(job_id=job_id, iteration=iteration, state=state_json, saved_at=utcnow()))


def record_success(s: Session, job_id: int, result: dict, evaluations: Sequence[dict],
                   trajectories: Sequence[tuple[str, bool, bytes]]) -> bool:
    """The final result, its evaluations and trajectories, and status succeeded — in one transaction.
    The job's checkpoint goes in the same transaction: a succeeded job is never resumed (a retry is
    a new job), and it was 11 % of a paper-scale job's bytes."""
    job = s.get(Job, job_id)
    if job is None or job.status != JobStatus.RUNNING:
        return False
    s.execute(delete(Checkpoint).where(Checkpoint.job_id == job_id))
    s.execute(delete(Result).where(Result.job_id == job_id))
    s.execute(delete(EvaluationRow).where(EvaluationRow.job_id == job_id))
    s.execute(delete(TrajectoryRow).where(TrajectoryRow.job_id == job_id))
    s.add(Result(job_id=job_id, best_cost=result["cost"], evaluations=result["evaluations"],
                 elapsed_s=result["elapsed_s"], **dict(zip(GAIN_NAMES, result["gains"], strict=True))))
    for e in evaluations:
        s.add(EvaluationRow(job_id=job_id, scenario=e["scenario"], wind=e["wind"], wind_seed=e["wind_seed"],
                            diverged=e["diverged"], exit_reason=e.get("exit_reason"),
                            **{k: e.get(k) for k in METRIC_FIELDS}))
    for scenario, wind, data in trajectories:
        s.add(TrajectoryRow(job_id=job_id, scenario=scenario, wind=wind, data=data))
    if result.get("stability") is not None:
        s.execute(delete(Analysis).where(Analysis.job_id == job_id, Analysis.kind == AnalysisKind.STABILITY))
        s.add(Analysis(job_id=job_id, kind=AnalysisKind.STABILITY, status=JobStatus.SUCCEEDED,
                       config={"dt": result["stability"].get("dt")}, summary=result["stability"],
                       code_version=job.code_version, finished_at=utcnow()))
    job.status = JobStatus.SUCCEEDED
    job.finished_at = utcnow()
    job.best_cost = result["cost"]
    job.iteration = job.iterations
    job.evaluations = result["evaluations"]
    job.elapsed_s = result["elapsed_s"]
    job.steps_simulated = result.get("steps_simulated")
    job.error = None
    return True


def finish_job(s: Session, job_id: int, status: JobStatus, error: str | None = None,
               from_statuses: Sequence[JobStatus] = (JobStatus.RUNNING,)) -> bool:
    """running → failed | cancelled (or queued → cancelled); False if the job was not in ``from_statuses``."""
    n = _rowcount(s.execute(update(Job).where(Job.id == job_id, Job.status.in_(list(from_statuses)))
                            .values(status=status, finished_at=utcnow(), error=error)))
    return bool(n)


def set_status(s: Session, job_id: int, status: JobStatus, from_statuses: Sequence[JobStatus]) -> bool:
    n = _rowcount(s.execute(update(Job).where(Job.id == job_id, Job.status.in_(list(from_statuses)))
                            .values(status=status)))
    return bool(n)


def annotate_job(s: Session, job_id: int, *, label: str | None = None, tags: Sequence[str] | None = None,
                 notes: str | None = None) -> Job | None:
    """Set a job's label, tags or notes after submission (None leaves a field as it is). These
    describe the run; nothing that decides its result can change this way."""
    job = s.get(Job, job_id)
    if job is None:
        return None
    if label is not None:
        job.label = label
    if tags is not None:
        job.tags = list(tags)
    if notes is not None:
        job.notes = notes
    s.flush()
    return job


def delete_job(s: Session, job_id: int) -> bool:
    """Delete a finished job and its rows (explicitly, not relying on the database's cascades)."""
    job = s.get(Job, job_id)
    if job is None or job.status not in FINISHED:
        return False
    models: tuple[Any, ...] = (ConvergenceRow, EvaluationRow, TrajectoryRow, Checkpoint, Result, Analysis)
    for model in models:
        s.execute(delete(model).where(model.job_id == job_id))
    s.delete(job)
    return True


class AnalysisKind(StrEnum):
    """``analyses.kind``."""

    STABILITY = "stability"
    ROBUSTNESS = "robustness"
    CROSSCHECK = "crosscheck"  # a flight in RotorPy beside quadtune's prediction (quadtune.crosscheck)


def analysis_dict(a: Analysis, *, data: bool = False) -> dict:
    """An analysis row for the API (``data``: include the per-sample arrays)."""
    out = {"id": a.id, "job_id": a.job_id, "kind": a.kind, "status": a.status, "config": a.config,
           "summary": a.summary, "error": a.error, "code_version": a.code_version,
           "created_at": iso(a.created_at), "finished_at": iso(a.finished_at)}
    if data:
        out["data"] = a.data
    return out


def job_analyses(s: Session, job_id: int) -> list[Analysis]:
    return list(s.scalars(select(Analysis).where(Analysis.job_id == job_id).order_by(Analysis.id)))


def get_analysis(s: Session, job_id: int, analysis_id: int) -> Analysis | None:
    a = s.get(Analysis, analysis_id)
    return a if a is not None and a.job_id == job_id else None


def create_study(s: Session, job_id: int, config: dict, code_version: str,
                 kind: AnalysisKind = AnalysisKind.ROBUSTNESS) -> Analysis:
    """A queued study (robustness or cross-check) of a job's best gains."""
    a = Analysis(job_id=job_id, kind=kind, status=JobStatus.QUEUED, config=config,
                 code_version=code_version)
    s.add(a)
    s.flush()
    return a


def pending_studies(s: Session, kind: AnalysisKind = AnalysisKind.ROBUSTNESS) -> list[Analysis]:
    """Studies of ``kind`` that were queued or running (e.g. when the service stopped), oldest first."""
    return list(s.scalars(select(Analysis).where(Analysis.kind == kind,
                                                 Analysis.status.in_([JobStatus.QUEUED, JobStatus.RUNNING]))
                          .order_by(Analysis.id)))


def finish_study(s: Session, analysis_id: int, *, summary: dict | None = None, data: dict | None = None,
                 error: str | None = None) -> Analysis | None:
    """A study's outcome: succeeded with ``summary``/``data``, or failed with ``error``."""
    a = s.get(Analysis, analysis_id)
    if a is None:
        return None
    a.status = JobStatus.FAILED if error is not None else JobStatus.SUCCEEDED
    a.summary, a.data, a.error, a.finished_at = summary, data, error, utcnow()
    return a


def convergence(s: Session, job_ids: Sequence[int]) -> list[ConvergenceRow]:
    return list(s.scalars(select(ConvergenceRow).where(ConvergenceRow.job_id.in_(list(job_ids)))
                          .order_by(ConvergenceRow.job_id, ConvergenceRow.iteration)))


def evaluations(s: Session, job_ids: Sequence[int]) -> list[EvaluationRow]:
    return list(s.scalars(select(EvaluationRow).where(EvaluationRow.job_id.in_(list(job_ids)))
                          .order_by(EvaluationRow.job_id, EvaluationRow.id)))


def trajectory_blob(s: Session, job_id: int, scenario: str, wind: bool) -> bytes | None:
    return s.scalar(select(TrajectoryRow.data).where(
        TrajectoryRow.job_id == job_id, TrajectoryRow.scenario == scenario, TrajectoryRow.wind == wind))


def trajectory_index(s: Session) -> dict[int, list[tuple[str, bool]]]:
    out: dict[int, list[tuple[str, bool]]] = {}
    for job_id, scen, wind in s.execute(select(TrajectoryRow.job_id, TrajectoryRow.scenario, TrajectoryRow.wind)
                                        .order_by(TrajectoryRow.job_id, TrajectoryRow.id)):
        out.setdefault(job_id, []).append((scen, bool(wind)))
    return out


# -- experiments --------------------------------------------------------------------------------


def create_experiment(s: Session, name: str, preset: str | None, config: dict) -> Experiment:
    exp = Experiment(id=next_id(s, Experiment), name=name, preset=preset, config=config)
    s.add(exp)
    s.flush()
    return exp


def experiment_dict(s: Session, exp: Experiment) -> dict:
    rows = s.execute(select(Job.id, Job.status).where(Job.experiment_id == exp.id).order_by(Job.id)).all()
    return experiment_to_dict(exp, [r[0] for r in rows], dict(Counter(r[1] for r in rows)))


def update_experiment(s: Session, exp_id: int, *, name: str | None = None,
                      notes: str | None = None) -> Experiment | None:
    """Rename an experiment or set its notes (None leaves a field as it is); None if it is gone."""
    exp = s.get(Experiment, exp_id)
    if exp is None:
        return None
    if name is not None:
        exp.name = name
    if notes is not None:
        exp.notes = notes
    s.flush()
    return exp


def list_experiments(s: Session, where: Any = None) -> list[Experiment]:
    """Every experiment, newest first; ``where``: a clause of ``store.filters.experiment_filter``."""
    q = select(Experiment)
    if where is not None:
        q = q.where(where)
    return list(s.scalars(q.order_by(Experiment.id.desc())))


def delete_experiment(s: Session, exp_id: int) -> bool:
    active = s.scalar(select(func.count()).select_from(Job).where(
        Job.experiment_id == exp_id, Job.status.in_(list(ACTIVE))))
    if active:
        return False
    for job_id in list(s.scalars(select(Job.id).where(Job.experiment_id == exp_id))):
        delete_job(s, job_id)
    exp = s.get(Experiment, exp_id)
    if exp is not None:
        s.delete(exp)
    return True
