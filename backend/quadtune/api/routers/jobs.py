"""``/api/jobs``: submit, list, read, cancel, retry, delete; convergence, evaluations, trajectory."""

from __future__ import annotations

from fastapi import APIRouter, Query, Response
from sqlalchemy.orm import Session

from quadtune.api.deps import ManagerDep, SessionDep
from quadtune.api.schemas import JobCreate
from quadtune.errors import NotFound
from quadtune.jobs import normalize_config
from quadtune.sim.trajectory import Trajectory
from quadtune.store import repository as repo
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


@router.post("", status_code=201)
def submit(body: JobCreate, m: ManagerDep, s: SessionDep) -> dict:
    if body.experiment_id is not None and s.get(Experiment, body.experiment_id) is None:
        raise NotFound(f"experiment {body.experiment_id} not found")
    cfg = normalize_config(body.algorithm, body.tuning_scenarios(), body.population, body.iterations, body.seed,
                           wind_seeds=body.wind_seeds, alpha=body.alpha, duration=body.duration, hyper=body.hyper,
                           lower=body.lower, upper=body.upper)
    return m.submit(cfg, experiment_id=body.experiment_id, label=body.label or "")


@router.get("")
def list_jobs(s: SessionDep, status: JobStatus | None = None, algorithm: str | None = None, scenario: str | None = None,
              experiment_id: int | None = None, limit: int = Query(100, ge=1, le=500),
              offset: int = Query(0, ge=0)) -> dict:
    jobs, total = repo.list_jobs(s, status=status, algorithm=algorithm, scenario=scenario,
                                 experiment_id=experiment_id, limit=limit, offset=offset)
    return {"items": repo.jobs_dicts(s, jobs), "total": total, "limit": limit, "offset": offset}


@router.get("/{job_id}")
def get_job(job_id: int, s: SessionDep) -> dict:
    return repo.job_dict(s, _job_or_404(s, job_id))


@router.post("/{job_id}/cancel")
def cancel(job_id: int, m: ManagerDep) -> dict:
    return m.cancel(job_id)


@router.post("/{job_id}/retry", status_code=201)
def retry(job_id: int, m: ManagerDep) -> dict:
    return m.retry(job_id)


@router.delete("/{job_id}", status_code=204)
def delete(job_id: int, m: ManagerDep) -> Response:
    m.delete(job_id)
    return Response(status_code=204)


@router.get("/{job_id}/convergence")
def convergence(job_id: int, s: SessionDep) -> list[dict]:
    _job_or_404(s, job_id)
    return [convergence_to_dict(r) for r in repo.convergence(s, [job_id])]


@router.get("/{job_id}/evaluations")
def evaluations(job_id: int, s: SessionDep) -> list[dict]:
    _job_or_404(s, job_id)
    return [r.to_dict() for r in repo.evaluations(s, [job_id])]


@router.get("/{job_id}/trajectory")
def trajectory(job_id: int, s: SessionDep, scenario: str = "step", wind: bool = False) -> dict:
    _job_or_404(s, job_id)
    blob = repo.trajectory_blob(s, job_id, scenario, wind)
    if blob is None:
        raise NotFound(f"job {job_id} has no trajectory for scenario {scenario!r} with wind={wind}")
    return {"job_id": job_id, "scenario": scenario, "wind": wind, **Trajectory.from_bytes(blob).to_json()}
