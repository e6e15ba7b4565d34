"""``/api/info`` and ``/api/meta``: what the service is, and what a submission form needs."""

from __future__ import annotations

from fastapi import APIRouter, Request

from quadtune import defaults
from quadtune.api.deps import SessionDep
from quadtune.api.models import READ, EstimatePublic, InfoPublic, MetaPublic, responses
from quadtune.api.schemas import (
    CROSSCHECK_DURATION_MAX,
    SPREAD_MAX,
    STUDY_SAMPLES_MAX,
    CrosscheckCreate,
    RobustnessCreate,
)
from quadtune.control import GAIN_NAMES, LOWER_BOUNDS, UPPER_BOUNDS
from quadtune.jobs import config as jc
from quadtune.jobs.estimate import measured_speed
from quadtune.names import METRIC_FIELDS
from quadtune.optim import OPTIMIZERS
from quadtune.optim.base import HYPER_ABS_MAX
from quadtune.rules import GAIN_BOUND_MAX
from quadtune.scenarios import PAPER_SCENARIOS, SCENARIOS, get_scenario
from quadtune.store.status import ACTIVE, FINISHED, RETRYABLE, JobStatus
from quadtune.version import ENGINE_VERSION, __version__, code_version

router = APIRouter(prefix="/api", tags=["info"])


@router.get("/info", operation_id="get_info", response_model=InfoPublic, responses=responses(*READ))
def info(request: Request) -> dict:
    st = request.app.state
    viewer = getattr(st, "viewer", None)
    ex = st.manager.executor
    cluster = ex.info() if hasattr(ex, "info") else {"executor": "local", "workers": st.settings.workers}
    return {
        "name": "quadtune",
        "version": __version__,
        "code_version": code_version(),
        "engine_version": ENGINE_VERSION,
        "executor": cluster["executor"],  # "local" (the worker pool) or "dask"
        "workers": cluster["workers"],  # worker processes (Dask: the cluster's workers now)
        "threads": cluster.get("threads"),
        "dask_scheduler": cluster.get("scheduler"),
        "executor_connected": cluster.get("connected", True),  # false while the Dask scheduler is away
        "viser_url": getattr(viewer, "url", None) if viewer is not None else None,
        "database": st.engine.dialect.name,
        "token_required": bool(st.settings.api_token),
    }


@router.get("/meta", operation_id="get_meta", response_model=MetaPublic, responses=responses(*READ))
def meta(request: Request) -> dict:
    return {
        "algorithms": {name: {"defaults": dict(cls.defaults),
                              "ranges": {k: list(cls.hyper_ranges.get(k, (-HYPER_ABS_MAX, HYPER_ABS_MAX)))
                                         for k in cls.defaults}}
                       for name, cls in OPTIMIZERS.items()},
        "scenarios": list(SCENARIOS),
        "paper_scenarios": list(PAPER_SCENARIOS),
        "gain_names": list(GAIN_NAMES),
        "lower_bounds": [float(v) for v in LOWER_BOUNDS],
        "upper_bounds": [float(v) for v in UPPER_BOUNDS],
        "metric_fields": list(METRIC_FIELDS),
        "job_statuses": {"all": [s.value for s in JobStatus], "finished": sorted(s.value for s in FINISHED),
                         "active": sorted(s.value for s in ACTIVE), "retryable": sorted(s.value for s in RETRYABLE)},
        "limits": {
            "population_min": jc.POPULATION_MIN, "population_max": jc.POPULATION_MAX,
            "iterations_min": jc.ITERATIONS_MIN, "iterations_max": jc.ITERATIONS_MAX,
            "budget_max": jc.BUDGET_MAX, "seeds_max": jc.SEEDS_MAX, "wind_seeds_max": jc.WIND_SEEDS_MAX,
            "batch_jobs_max": jc.BATCH_JOBS_MAX, "gain_bound_max": GAIN_BOUND_MAX,
            "flight_seconds_max": request.app.state.settings.flight_seconds_max,
            "max_body_bytes": request.app.state.settings.max_body_bytes,
        },
        "defaults": dict(jc.DEFAULTS),
        "dt": defaults.DT,
        "scenario_durations": {name: get_scenario(name).default_duration for name in SCENARIOS},
        "palette": list(defaults.PALETTE),
        "algorithm_colours": dict(defaults.ALGORITHM_COLOURS),
        "presets": {"paper": dict(jc.PAPER_PRESET)},
        "robustness": _robustness_form(),
        "crosscheck": _crosscheck_form(),
    }


def _crosscheck_form() -> dict:
    """The cross-check form's defaults and limits (``CrosscheckCreate``'s own) and whether this
    service can fly RotorPy at all (null, or the reason it cannot)."""
    from quadtune.external.modes import CrosscheckMode, rotorpy_available

    fields = CrosscheckCreate.model_fields
    return {"defaults": {name: fields[name].default for name in ("sim", "mode", "scenario", "duration", "wind_seed")},
            "modes": [m.value for m in CrosscheckMode], "duration_max": CROSSCHECK_DURATION_MAX,
            "unavailable": rotorpy_available()}


@router.get("/estimate", response_model=EstimatePublic, responses=responses(*READ))
def estimate(request: Request, s: SessionDep) -> dict:
    """The kernel's speed measured on this service's recent jobs, for the forms' time estimates."""
    ex = request.app.state.manager.executor
    workers = (ex.info() if hasattr(ex, "info") else {}).get("workers") or request.app.state.settings.workers
    return measured_speed(s, int(workers)).to_dict()


def _robustness_form() -> dict:
    """The study form's defaults and limits: ``RobustnessCreate``'s own, so the dashboard offers what
    ``POST /api/jobs/{id}/robustness`` does when a field is left out."""
    fields = RobustnessCreate.model_fields
    return {"defaults": {name: fields[name].default for name in ("samples", "spread", "scenario", "wind")},
            "samples_max": STUDY_SAMPLES_MAX, "spread_max": SPREAD_MAX}
