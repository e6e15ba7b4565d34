"""``/api/experiments`` (batches: algorithms × seeds × scenarios) and the comparisons."""

from __future__ import annotations

from fastapi import APIRouter, Query, Request, Response
from sqlalchemy.orm import Session

from quadtune.api.deps import ExperimentId, FilterQuery, ManagerDep, SessionDep, parse_ids, where_of
from quadtune.api.models import (
    READ,
    WRITE,
    ComparisonPublic,
    ExperimentDetailPublic,
    ExperimentPublic,
    TransferPublic,
    responses,
)
from quadtune.api.schemas import ExperimentCreate, ExperimentUpdate, stability_fields
from quadtune.api.validation import field_error
from quadtune.jobs import normalize_config
from quadtune.jobs.config import BudgetExceeded, check_flight_budget
from quadtune.scenarios import get_scenario
from quadtune.store import repository as repo
from quadtune.store.comparison import compare_jobs, transfer_of_jobs
from quadtune.store.filters import experiment_filter
from quadtune.store.models import Experiment

router = APIRouter(prefix="/api", tags=["experiments"])


def _exp_or_404(s: Session, exp_id: int) -> Experiment:
    return repo.require_experiment(s, exp_id)


@router.post("/experiments", operation_id="create_experiment",
             response_model=ExperimentDetailPublic, status_code=201, responses=responses(*WRITE))
def create(body: ExperimentCreate, m: ManagerDep, request: Request) -> dict:
    jobs = []
    for scen in body.scenarios:  # queued in this order: scenario, algorithm, seed
        name = get_scenario(scen).name
        for alg in body.algorithms:
            for seed in body.seeds:
                cfg = normalize_config(alg, [scen], body.population, body.iterations, seed, wind_seeds=body.wind_seeds,
                                       alpha=body.alpha, duration=body.duration, hyper=body.hyper.get(alg),
                                       lower=body.lower, upper=body.upper,
                                       vehicle=None if body.vehicle is None else body.vehicle.model_dump(),
                                       **stability_fields(body))
                try:
                    check_flight_budget(cfg, request.app.state.settings.flight_seconds_max)
                except BudgetExceeded as exc:
                    raise field_error(["body", "iterations"], f"{alg} on {name}: {exc}") from None
                jobs.append((cfg, f"{alg} {name} seed {seed}"))
    return m.submit_batch(body.name, body.preset, body.model_dump(), jobs)


@router.get("/experiments", operation_id="list_experiments",
            response_model=list[ExperimentPublic], responses=responses(*READ))
def list_experiments(s: SessionDep, filter: FilterQuery = None) -> list[dict]:  # noqa: A002
    return [repo.experiment_dict(s, e) for e in repo.list_experiments(s, where_of(experiment_filter, filter))]


@router.get("/experiments/{exp_id}", operation_id="get_experiment",
            response_model=ExperimentDetailPublic, responses=responses(*READ, 404))
def get_experiment(exp_id: ExperimentId, s: SessionDep) -> dict:
    exp = _exp_or_404(s, exp_id)
    out = repo.experiment_dict(s, exp)
    jobs, _ = repo.list_jobs(s, experiment_id=exp_id, limit=10_000, newest_first=False)
    out["jobs"] = repo.jobs_dicts(s, jobs)
    return out


@router.patch("/experiments/{exp_id}", operation_id="update_experiment",
              response_model=ExperimentPublic, responses=responses(*WRITE, 404))
def update_experiment(exp_id: ExperimentId, body: ExperimentUpdate, s: SessionDep) -> dict:
    """Rename an experiment or set its notes."""
    exp = _exp_or_404(s, exp_id)
    repo.update_experiment(s, exp_id, name=body.name, notes=body.notes)
    s.commit()
    return repo.experiment_dict(s, exp)


@router.delete("/experiments/{exp_id}", operation_id="delete_experiment",
               status_code=204, response_class=Response, responses=responses(*WRITE, 404, 409))
def delete_experiment(exp_id: ExperimentId, m: ManagerDep) -> Response:
    m.delete_experiment(exp_id)
    return Response(status_code=204)


@router.get("/experiments/{exp_id}/comparison", operation_id="get_experiment_comparison",
            response_model=ComparisonPublic, responses=responses(*READ, 404))
def experiment_comparison(exp_id: ExperimentId, s: SessionDep) -> dict:
    _exp_or_404(s, exp_id)
    jobs, _ = repo.list_jobs(s, experiment_id=exp_id, limit=10_000)
    return compare_jobs(s, [j.id for j in jobs])


@router.get("/compare", operation_id="compare_jobs", response_model=ComparisonPublic, responses=responses(*READ, 404))
def compare(s: SessionDep, jobs: str = Query(..., description="comma list of job ids")) -> dict:
    ids = parse_ids(jobs) or []
    repo.require_jobs(s, ids)
    return compare_jobs(s, ids)


@router.get("/compare/transfer", response_model=TransferPublic, responses=responses(*READ, 404))
def compare_transfer(s: SessionDep, jobs: str = Query(..., description="comma list of job ids")) -> dict:
    """The transfer table of these jobs: per algorithm × tuning set-up × model, how many survived
    RotorPy's full model and the RotorPy/quadtune ratios, from their stored cross-checks."""
    ids = parse_ids(jobs) or []
    repo.require_jobs(s, ids)
    return transfer_of_jobs(s, ids)
