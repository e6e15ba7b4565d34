"""``/api/jobs``: submit, list, read, cancel, retry, delete; convergence, evaluations, trajectory;
stability and Monte Carlo robustness analyses and RotorPy cross-checks of the best gains."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Path, Query, Request, Response
from sqlalchemy.orm import Session

from quadtune.api.deps import ID_MAX, ExperimentFilter, FilterQuery, JobId, ManagerDep, SessionDep, where_of
from quadtune.api.models import (
    READ,
    WRITE,
    AnalysisDataPublic,
    AnalysisPublic,
    ConvergenceRowPublic,
    CrosscheckPublic,
    EvaluationRowPublic,
    JobAnalysesPublic,
    JobListPublic,
    JobPublic,
    TrajectoryPublic,
    responses,
)
from quadtune.api.schemas import (
    AlgorithmName,
    CrosscheckCreate,
    JobCreate,
    JobUpdate,
    RobustnessCreate,
    ScenarioName,
    stability_fields,
)
from quadtune.api.validation import field_error
from quadtune.errors import NotFound
from quadtune.jobs import normalize_config
from quadtune.jobs.config import BudgetExceeded, check_flight_budget
from quadtune.sim.trajectory import Trajectory
from quadtune.store import repository as repo
from quadtune.store.filters import job_filter
from quadtune.store.models import Experiment
from quadtune.store.serialize import convergence_to_dict
from quadtune.store.status import JobStatus

router = APIRouter(prefix="/api/jobs", tags=["jobs"])


def _job_or_404(s: Session, job_id: int):
    """The job, or ``NotFound`` (the app's exception handler answers 404)."""
    job = repo.get_job(s, job_id)
    if job is None:
        raise NotFound(f"job {job_id} not found")
    return job


@router.post("", operation_id="create_job", response_model=JobPublic, status_code=201, responses=responses(*WRITE, 404))
def submit(body: JobCreate, m: ManagerDep, s: SessionDep, request: Request) -> dict:
    if body.experiment_id is not None and s.get(Experiment, body.experiment_id) is None:
        raise NotFound(f"experiment {body.experiment_id} not found")
    cfg = normalize_config(body.algorithm, body.tuning_scenarios(), body.population, body.iterations, body.seed,
                           wind_seeds=body.wind_seeds, alpha=body.alpha, duration=body.duration, hyper=body.hyper,
                           lower=body.lower, upper=body.upper,
                           vehicle=None if body.vehicle is None else body.vehicle.model_dump(),
                           **stability_fields(body))
    try:
        check_flight_budget(cfg, request.app.state.settings.flight_seconds_max)
    except BudgetExceeded as exc:
        raise field_error(["body", "iterations"], str(exc)) from None
    return m.submit(cfg, experiment_id=body.experiment_id, label=body.label or "")


@router.get("", operation_id="list_jobs", response_model=JobListPublic, responses=responses(*READ))
def list_jobs(s: SessionDep, status: JobStatus | None = None, algorithm: AlgorithmName | None = None,
              scenario: ScenarioName | None = None,
              experiment_id: ExperimentFilter = None, limit: int = Query(100, ge=1, le=500),
              offset: int = Query(0, ge=0, le=ID_MAX), filter: FilterQuery = None) -> dict:  # noqa: A002
    jobs, total = repo.list_jobs(s, status=status, algorithm=algorithm, scenario=scenario,
                                 experiment_id=experiment_id, limit=limit, offset=offset,
                                 where=where_of(job_filter, filter))
    return {"items": repo.jobs_dicts(s, jobs), "total": total, "limit": limit, "offset": offset}


@router.get("/{job_id}", operation_id="get_job", response_model=JobPublic, responses=responses(*READ, 404))
def get_job(job_id: JobId, s: SessionDep) -> dict:
    return repo.job_dict(s, _job_or_404(s, job_id))


@router.patch("/{job_id}", operation_id="update_job", response_model=JobPublic, responses=responses(*WRITE, 404))
def annotate(job_id: JobId, body: JobUpdate, m: ManagerDep) -> dict:
    """Label, tags and notes, editable after submission (nothing that decides the result)."""
    return m.annotate(job_id, label=body.label, tags=body.tags, notes=body.notes)


@router.post("/{job_id}/cancel", operation_id="cancel_job",
             response_model=JobPublic, responses=responses(*WRITE, 404, 409))
def cancel(job_id: JobId, m: ManagerDep) -> dict:
    return m.cancel(job_id)


@router.post("/{job_id}/retry", operation_id="retry_job",
             response_model=JobPublic, status_code=201, responses=responses(*WRITE, 404, 409))
def retry(job_id: JobId, m: ManagerDep) -> dict:
    return m.retry(job_id)


@router.delete("/{job_id}", operation_id="delete_job",
               status_code=204, response_class=Response, responses=responses(*WRITE, 404, 409))
def delete(job_id: JobId, m: ManagerDep) -> Response:
    m.delete(job_id)
    return Response(status_code=204)


@router.get("/{job_id}/convergence", operation_id="get_job_convergence",
            response_model=list[ConvergenceRowPublic], responses=responses(*READ, 404))
def convergence(job_id: JobId, s: SessionDep) -> list[dict]:
    _job_or_404(s, job_id)
    return [convergence_to_dict(r) for r in repo.convergence(s, [job_id])]


@router.get("/{job_id}/evaluations", operation_id="get_job_evaluations",
            response_model=list[EvaluationRowPublic], responses=responses(*READ, 404))
def evaluations(job_id: JobId, s: SessionDep) -> list[dict]:
    _job_or_404(s, job_id)
    return [r.to_dict() for r in repo.evaluations(s, [job_id])]


@router.get("/{job_id}/trajectory", operation_id="get_job_trajectory",
            response_model=TrajectoryPublic, responses=responses(*READ, 404))
def trajectory(job_id: JobId, s: SessionDep, scenario: ScenarioName = "step", wind: bool = False) -> dict:
    _job_or_404(s, job_id)
    blob = repo.trajectory_blob(s, job_id, scenario, wind)
    if blob is None:
        raise NotFound(f"job {job_id} has no trajectory for scenario {scenario!r} with wind={wind}")
    return {"job_id": job_id, "scenario": scenario, "wind": wind, **Trajectory.from_bytes(blob).to_json()}


@router.get("/{job_id}/analysis", operation_id="get_job_analysis",
            response_model=JobAnalysesPublic, responses=responses(*READ, 404))
def analysis(job_id: JobId, s: SessionDep) -> dict:
    """The stability summary stored with the job's result (null before it succeeded, or for a job
    from before the analyses existed) and its robustness studies (summaries, no per-sample data)."""
    _job_or_404(s, job_id)
    rows = repo.job_analyses(s, job_id)
    stab = next((a.summary for a in rows if a.kind == repo.AnalysisKind.STABILITY), None)
    return {"job_id": job_id, "stability": stab,
            "robustness": [repo.analysis_dict(a) for a in rows if a.kind == repo.AnalysisKind.ROBUSTNESS],
            "crosschecks": [repo.analysis_dict(a) for a in rows if a.kind == repo.AnalysisKind.CROSSCHECK]}


@router.post("/{job_id}/robustness", operation_id="create_robustness_study",
             response_model=AnalysisPublic, status_code=202,
             responses=responses(*WRITE, 404, 409))
def start_robustness(job_id: JobId, body: RobustnessCreate, s: SessionDep, request: Request) -> dict:
    """Queue a Monte Carlo study of the job's best gains; progress arrives as ``robustness`` events."""
    _job_or_404(s, job_id)
    s.close()
    return request.app.state.studies.submit(job_id, body.model_dump())


@router.get("/{job_id}/robustness/{analysis_id}", operation_id="get_robustness_study",
            response_model=AnalysisDataPublic, responses=responses(*READ, 404))
def get_robustness(job_id: JobId, analysis_id: Annotated[int, Path(ge=1, le=ID_MAX)], s: SessionDep) -> dict:
    """One study with its per-sample metrics, parameters and wind seeds."""
    _job_or_404(s, job_id)
    a = repo.get_analysis(s, job_id, analysis_id)
    if a is None or a.kind != repo.AnalysisKind.ROBUSTNESS:
        raise NotFound(f"job {job_id} has no robustness study {analysis_id}")
    return repo.analysis_dict(a, data=True)


@router.post("/{job_id}/crosscheck", response_model=CrosscheckPublic, status_code=202,
             responses=responses(*WRITE, 404, 409))
def start_crosscheck(job_id: JobId, body: CrosscheckCreate, s: SessionDep, request: Request) -> dict:
    """Queue a flight of the job's best gains in RotorPy beside quadtune's prediction (seconds of CPU
    per flown second: background work); progress arrives as ``crosscheck`` events. 409 where the
    service has no rotorpy (``pip install 'quadtune[rotorpy]'``)."""
    _job_or_404(s, job_id)
    s.close()
    return request.app.state.crosschecks.submit(job_id, body.model_dump())


@router.get("/{job_id}/crosscheck/{analysis_id}", response_model=CrosscheckPublic, responses=responses(*READ, 404))
def get_crosscheck(job_id: JobId, analysis_id: Annotated[int, Path(ge=1, le=ID_MAX)], s: SessionDep) -> dict:
    """One cross-check."""
    _job_or_404(s, job_id)
    a = repo.get_analysis(s, job_id, analysis_id)
    if a is None or a.kind != repo.AnalysisKind.CROSSCHECK:
        raise NotFound(f"job {job_id} has no cross-check {analysis_id}")
    return repo.analysis_dict(a)
