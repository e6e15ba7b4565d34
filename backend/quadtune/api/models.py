"""Response models (``*Public``): what each route answers, as OpenAPI documents it (docs/api.md has
the prose). They describe the shapes ``quadtune.store.serialize`` and the routers build; every model
allows extra keys, so a field added to a shape later is passed through (and should be added here).

``ERRORS``/``responses(...)`` document every status a route can answer besides its success: the
front door's (``quadtune.api.guards``: 403, 413, 415, 421), the token's 401, validation's 422, the
store's 503, and per route 404/409.
"""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict, Field


class _Public(BaseModel):
    model_config = ConfigDict(extra="allow")


class ErrorPublic(_Public):
    detail: str = Field(description="one line saying what went wrong")


class FieldErrorPublic(_Public):
    type: str
    loc: list[str | int] = Field(description='where: ["body", "lower", 3], ["query", "jobs"], ...')
    msg: str


class ValidationErrorPublic(_Public):
    detail: list[FieldErrorPublic]


class JobPublic(_Public):
    id: int
    experiment_id: int | None = None
    label: str
    status: str = Field(description="queued | running | succeeded | failed | cancelled")
    algorithm: str
    scenario: str
    scenarios: list[Any]
    population: int
    iterations: int
    seed: int
    wind_seeds: list[int]
    alpha: float
    duration: float | None = None
    hyper: dict[str, float]
    lower: list[float]
    upper: list[float]
    created_at: str | None = None
    started_at: str | None = None
    finished_at: str | None = None
    iteration: int | None = None
    evaluations: int | None = None
    elapsed_s: float | None = None
    steps_simulated: int | None = None
    eta_s: float | None = None
    best_cost: float | None = None
    gains: list[float] | None = None
    error: str | None = None
    code_version: str | None = None
    attempts: int | None = None
    config: dict[str, Any]


class JobListPublic(_Public):
    items: list[JobPublic]
    total: int
    limit: int
    offset: int


class ConvergenceRowPublic(_Public):
    iteration: int
    best_cost: float | None = None
    mean_cost: float | None = None
    evaluations: int | None = None
    elapsed_s: float | None = None


class EvaluationRowPublic(_Public):
    """One evaluation flight's metrics (``metric_fields`` of /api/meta; ``null`` where undefined)."""

    scenario: str
    wind: bool
    wind_seed: int | None = None
    diverged: bool


class TrajectoryPublic(_Public):
    job_id: int
    scenario: str
    wind: bool


class ExperimentPublic(_Public):
    id: int
    name: str
    preset: str | None = None
    created_at: str | None = None
    config: dict[str, Any]
    job_ids: list[int]
    status_counts: dict[str, int]
    jobs: list[JobPublic] | None = Field(None, description="with POST and GET /api/experiments/{id}")


class ComparisonPublic(_Public):
    """Per-tuner statistics over seeds (docs/api.md, "Comparison")."""


class AnalysisPublic(_Public):
    """A job's stored analyses, or one robustness study (docs/api.md)."""


class InfoPublic(_Public):
    name: str
    version: str
    code_version: str
    workers: int | None = None
    viser_url: str | None = None
    database: str
    token_required: bool


class MetaPublic(_Public):
    algorithms: dict[str, Any]
    scenarios: list[str]
    paper_scenarios: list[str]
    gain_names: list[str]
    lower_bounds: list[float]
    upper_bounds: list[float]
    metric_fields: list[str]
    limits: dict[str, float | int]
    defaults: dict[str, Any]
    presets: dict[str, Any]


class ViewerInfoPublic(_Public):
    enabled: bool
    port: int | None = None
    url: str | None = None
    embed_url: str | None = None
    selection_path: str


def _err(description: str, model: type[BaseModel] = ErrorPublic) -> dict:
    return {"model": model, "description": description}


ERRORS: dict[int, dict] = {
    400: _err("the request could not be read (malformed JSON, a bad Content-Length)"),
    401: _err("a token is configured and this request lacks it (state-changing requests only)"),
    403: _err("a state-changing request from another site (Origin, Sec-Fetch-Site)"),
    404: _err("no such job, experiment, trajectory or analysis"),
    409: _err("the command does not fit the job's state"),
    413: _err("the request body is over the limit (limits.max_body_bytes of /api/meta)"),
    415: _err("a state-changing request whose body is not JSON"),
    421: _err("the Host header names a host this service does not serve (--allowed-host)"),
    422: _err("a field or parameter is invalid; loc names it", ValidationErrorPublic),
    503: _err("the store cannot write (a full disk, a read-only folder): the reason in detail"),
}
READ = (400, 421, 422, 503)
WRITE = (*READ, 401, 403, 413, 415)


def responses(*statuses: int) -> dict[int | str, dict[str, Any]]:
    """The ``responses=`` of a route: these error statuses documented with their models."""
    return {s: ERRORS[s] for s in sorted(set(statuses))}


CSV: dict[int | str, dict[str, Any]] = {200: {
    "content": {"text/csv": {"schema": {"type": "string"}},
                "application/json": {"schema": {"type": "array", "items": {"type": "object"}}}},
    "description": "rows as CSV (.csv) or as a JSON array of objects (.json)"}}



def json_responses(*statuses: int) -> dict[int | str, dict[str, Any]]:
    """Like ``responses`` for a route whose success is not JSON (an HTML page): its errors still are."""
    return {st: {"description": ERRORS[st]["description"],
                 "content": {"application/json": {"schema": {"type": "object", "properties": {"detail": {}}}}}}
            for st in sorted(set(statuses))}
