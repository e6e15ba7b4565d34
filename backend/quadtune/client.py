"""A Python client of a running quadtune service (``quadtune serve``; docs/api.md).

``Client(url, token=None)`` speaks the REST API over httpx and answers with the very pydantic
models the service declares its responses with (``quadtune.api.models``: ``JobPublic``,
``ComparisonPublic``...), so a field the service adds is a field here, typed, with no second copy::

    from quadtune.client import Client

    with Client("http://127.0.0.1:8000") as qt:
        job = qt.submit(algorithm="pso", scenario="circle", population=40, iterations=50, seed=1)
        job = qt.wait(job.id)                    # on the event stream, not by polling
        print(job.status, job.best_cost, job.gains)
        cmp = qt.compare([job.id, other.id])

Refusals raise ``ServiceError`` subclasses carrying the server's own message (a 422 names the
field: ``population: Input should be less than or equal to 1000``): ``BadRequest`` (400, 413, 415,
422; also a ``ConfigError``), ``Unauthorized`` (401, 403), ``JobNotFound`` (404; a ``NotFound``),
``JobConflict`` (409; a ``Conflict``), ``ServiceUnavailable`` (5xx, or no answer at all).
"""

from __future__ import annotations

import builtins
import json
import time
from collections.abc import Iterator, Mapping, Sequence
from typing import Any, Literal

import httpx
from pydantic import BaseModel, TypeAdapter

from quadtune.api.models import (
    ComparisonPublic,
    ConvergenceExportRowPublic,
    ConvergenceRowPublic,
    EvaluationRowPublic,
    ExperimentDetailPublic,
    InfoPublic,
    JobExportRowPublic,
    JobListPublic,
    JobPublic,
    MetaPublic,
    MetricsExportRowPublic,
    TrajectoryPublic,
)
from quadtune.api.schemas import ExperimentCreate, JobCreate
from quadtune.errors import ConfigError, Conflict, NotFound, ServiceError
from quadtune.store.status import FINISHED

TOKEN_ENV = "QUADTUNE_API_TOKEN"  # the CLI's source of the token (the service reads the same name)
TIMEOUT_S = 30.0  # one request; ``wait`` has its own timeout
STREAM_READ_S = 40.0  # the event stream sends a keep-alive every 15 s: silence this long is a dead link
EXPORT_ROWS: dict[str, Any] = {"jobs": JobExportRowPublic, "convergence": ConvergenceExportRowPublic,
                               "metrics": MetricsExportRowPublic}


class BadRequest(ServiceError, ConfigError):
    """400, 413, 415 or 422: the request itself is wrong (the message names the field)."""


class Unauthorized(ServiceError):
    """401 or 403: no token, a wrong one, or a request the service refuses from here."""


class JobNotFound(ServiceError, NotFound):
    """404: no such job, experiment, trajectory or study."""


class JobConflict(ServiceError, Conflict):
    """409: the command does not fit the job's state (cancelling a finished job...)."""


class ServiceUnavailable(ServiceError):
    """A 5xx, or no answer: the service is down, unreachable, or cannot write its store."""


def _where(loc: Any) -> str:
    """``["body", "lower", 3]`` → ``lower[3]``; ``["query", "jobs"]`` → ``jobs``."""
    parts = list(loc or [])
    if parts and parts[0] in ("body", "query", "path"):
        parts = parts[1:]
    out = ""
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "request"


def error_message(detail: Any, fallback: str) -> str:
    """One line from an error body's ``detail``: the text, or each field error as ``field: msg``."""
    if isinstance(detail, str) and detail:
        return detail
    if isinstance(detail, list) and detail:
        return "; ".join(f"{_where(e.get('loc'))}: {e.get('msg')}" if isinstance(e, dict) else str(e)
                         for e in detail[:5])
    return fallback


def raise_for_status(response: httpx.Response) -> None:
    """The ``ServiceError`` a refused request is, with the server's message; nothing on success."""
    status = response.status_code
    if status < 400:
        return
    try:
        detail = response.json().get("detail")
    except (ValueError, AttributeError):
        detail = response.text[:500]
    message = f"{error_message(detail, response.reason_phrase or 'refused')} (HTTP {status})"
    kind: type[ServiceError] = (JobNotFound if status == 404 else JobConflict if status == 409
                                else Unauthorized if status in (401, 403) else BadRequest if status < 500
                                else ServiceUnavailable)
    raise kind(message, status, detail)


def sse_events(lines: Iterator[str]) -> Iterator[tuple[str, Any]]:
    """(kind, data) of each event of a ``text/event-stream``; a comment line is (":", its text)."""
    kind, data = "message", []
    for line in lines:
        if line.startswith(":"):
            yield ":", line[1:].strip()
        elif line.startswith("event:"):
            kind = line[6:].strip()
        elif line.startswith("data:"):
            data.append(line[5:].lstrip())
        elif line == "" and data:
            yield kind, json.loads("\n".join(data))
            kind, data = "message", []


class Client:
    """A quadtune service at ``url``; ``token`` is sent as ``Authorization: Bearer`` (the service
    asks for it on state-changing requests when ``QUADTUNE_API_TOKEN`` is set there)."""

    def __init__(self, url: str, token: str | None = None, *, timeout: float = TIMEOUT_S,
                 transport: httpx.BaseTransport | None = None):
        self.url = url.rstrip("/")
        headers = {"Authorization": f"Bearer {token}"} if token else {}
        self._http = httpx.Client(base_url=self.url, headers=headers, timeout=timeout, transport=transport)

    def __enter__(self) -> Client:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()

    def close(self) -> None:
        self._http.close()

    # -- plumbing ---------------------------------------------------------------------------
    def _request(self, method: str, path: str, **kwargs: Any) -> httpx.Response:
        try:
            response = self._http.request(method, path, **kwargs)
        except httpx.HTTPError as exc:
            raise ServiceUnavailable(f"no answer from the quadtune service at {self.url}: {exc}") from None
        raise_for_status(response)
        return response

    def _json(self, method: str, path: str, **kwargs: Any) -> Any:
        return self._request(method, path, **kwargs).json()

    # -- jobs -------------------------------------------------------------------------------
    def submit(self, job: JobCreate | Mapping[str, Any] | None = None, /, **fields: Any) -> JobPublic:
        """Queue one tuning job: a ``JobCreate``, a dict of its fields, or the fields as keywords
        (these win). Only what is given is sent: the service fills in its defaults and checks it."""
        body = job.model_dump(exclude_unset=True) if isinstance(job, JobCreate) else dict(job or {})
        body.update(fields)
        return JobPublic.model_validate(self._json("POST", "/api/jobs", json=body))

    def list(self, *, status: str | None = None, algorithm: str | None = None, scenario: str | None = None,
             experiment_id: int | None = None, limit: int = 100, offset: int = 0) -> JobListPublic:
        """One page of jobs, newest first (``total`` counts them all)."""
        params = {k: v for k, v in {"status": status, "algorithm": algorithm, "scenario": scenario,
                                    "experiment_id": experiment_id, "limit": limit, "offset": offset}.items()
                  if v is not None}
        return JobListPublic.model_validate(self._json("GET", "/api/jobs", params=params))

    def get(self, job_id: int) -> JobPublic:
        return JobPublic.model_validate(self._json("GET", f"/api/jobs/{int(job_id)}"))

    def cancel(self, job_id: int) -> JobPublic:
        return JobPublic.model_validate(self._json("POST", f"/api/jobs/{int(job_id)}/cancel"))

    def retry(self, job_id: int) -> JobPublic:
        return JobPublic.model_validate(self._json("POST", f"/api/jobs/{int(job_id)}/retry"))

    def delete(self, job_id: int) -> None:
        self._request("DELETE", f"/api/jobs/{int(job_id)}")

    def wait(self, job_id: int, timeout: float | None = None) -> JobPublic:
        """The job once it has finished (succeeded, failed or cancelled), waiting on the event
        stream: subscribed first (the stream's ``: connected`` line), then the job is read once, so
        an end between the two is not missed; after that only its events are read, no polling. A
        stream the server ends (a restart) is reopened. ``TimeoutError`` after ``timeout`` s."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            left = None if deadline is None else deadline - time.monotonic()
            if left is not None and left <= 0:
                raise TimeoutError(f"job {job_id} had not finished after {timeout} s")
            read_s = STREAM_READ_S if left is None else min(STREAM_READ_S, left)
            try:
                with self._http.stream("GET", "/api/events", params={"job_id": int(job_id)},
                                       timeout=httpx.Timeout(self._http.timeout.connect, read=read_s)) as r:
                    if r.status_code >= 400:
                        r.read()
                        raise_for_status(r)
                    events = sse_events(r.iter_lines())
                    for kind, _text in events:  # subscribed once the first comment line arrives
                        if kind == ":":
                            break
                    job = self.get(job_id)
                    if job.status in FINISHED:
                        return job
                    for kind, data in events:
                        if kind == "job" and data.get("status") in FINISHED:
                            return JobPublic.model_validate(data)
                        if kind == "deleted":
                            raise JobNotFound(f"job {job_id} was deleted while waited for", 404)
                        if deadline is not None and time.monotonic() > deadline:
                            break
            except httpx.TimeoutException:
                pass  # silence past the keep-alive, or the deadline: the loop decides
            except httpx.HTTPError as exc:
                raise ServiceUnavailable(f"no answer from the quadtune service at {self.url}: {exc}") from None

    def convergence(self, job_id: int) -> builtins.list[ConvergenceRowPublic]:
        rows = self._json("GET", f"/api/jobs/{int(job_id)}/convergence")
        return TypeAdapter(list[ConvergenceRowPublic]).validate_python(rows)

    def evaluations(self, job_id: int) -> builtins.list[BaseModel]:
        """The best gains' evaluation flights (``EvaluationRowPublic``: one per scenario × wind)."""
        rows = self._json("GET", f"/api/jobs/{int(job_id)}/evaluations")
        return [EvaluationRowPublic.model_validate(r) for r in rows]

    def trajectory(self, job_id: int, scenario: str = "step", wind: bool = False) -> TrajectoryPublic:
        return TrajectoryPublic.model_validate(self._json(
            "GET", f"/api/jobs/{int(job_id)}/trajectory", params={"scenario": scenario, "wind": wind}))

    # -- experiments, comparisons, exports -------------------------------------------------------
    def submit_experiment(self, experiment: ExperimentCreate | Mapping[str, Any] | None = None, /,
                          **fields: Any) -> ExperimentDetailPublic:
        """Queue a batch (algorithms × seeds × scenarios) as one experiment, with its jobs."""
        body = (experiment.model_dump(exclude_unset=True) if isinstance(experiment, ExperimentCreate)
                else dict(experiment or {}))
        body.update(fields)
        return ExperimentDetailPublic.model_validate(self._json("POST", "/api/experiments", json=body))

    def experiment(self, experiment_id: int) -> ExperimentDetailPublic:
        return ExperimentDetailPublic.model_validate(self._json("GET", f"/api/experiments/{int(experiment_id)}"))

    def compare(self, job_ids: Sequence[int] | None = None, *, experiment_id: int | None = None) -> ComparisonPublic:
        """Statistics over seeds of the succeeded jobs named, or of an experiment's jobs."""
        if (job_ids is None) == (experiment_id is None):
            raise TypeError("compare takes job_ids or experiment_id (one of them)")
        if experiment_id is not None:
            data = self._json("GET", f"/api/experiments/{int(experiment_id)}/comparison")
        else:
            data = self._json("GET", "/api/compare", params={"jobs": ",".join(str(int(j)) for j in job_ids or ())})
        return ComparisonPublic.model_validate(data)

    def export(self, kind: Literal["jobs", "convergence", "metrics"], fmt: Literal["json", "csv"] = "json", *,
               experiment_id: int | None = None,
               job_ids: Sequence[int] | None = None) -> builtins.list[BaseModel] | str:
        """The flat rows of ``/api/export/{kind}.{fmt}``: typed rows (json) or the CSV text."""
        if kind not in EXPORT_ROWS or fmt not in ("json", "csv"):
            raise ValueError(f"no export {kind}.{fmt}; kinds: {', '.join(EXPORT_ROWS)}; formats: json, csv")
        params: dict[str, Any] = {}
        if experiment_id is not None:
            params["experiment_id"] = int(experiment_id)
        if job_ids:
            params["jobs"] = ",".join(str(int(j)) for j in job_ids)
        r = self._request("GET", f"/api/export/{kind}.{fmt}", params=params)
        if fmt == "csv":
            return r.text
        return [EXPORT_ROWS[kind].model_validate(row) for row in r.json()]

    # -- the service ----------------------------------------------------------------------------
    def info(self) -> InfoPublic:
        return InfoPublic.model_validate(self._json("GET", "/api/info"))

    def meta(self) -> MetaPublic:
        return MetaPublic.model_validate(self._json("GET", "/api/meta"))
