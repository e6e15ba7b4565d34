"""Request-scoped access to the store and the job manager (the API token is checked in ``guards``)."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Annotated, Any

from fastapi import Depends, HTTPException, Path, Query, Request
from sqlalchemy.orm import Session

from quadtune.jobs import JobManager
from quadtune.store.filters import FilterError
from quadtune.store.models import ID_MAX

IDS_MAX = 10_000


def session(request: Request) -> Iterator[Session]:
    with request.app.state.session_factory() as s:
        yield s


def manager(request: Request) -> JobManager:
    return request.app.state.manager


def parse_ids(text: str | None, field: str = "jobs") -> list[int] | None:
    if text is None or text == "":
        return None
    parts = [v.strip() for v in text.split(",") if v.strip()]
    if len(parts) > IDS_MAX or not all(p.isascii() and p.isdigit() and 1 <= int(p) <= ID_MAX for p in parts):
        raise HTTPException(422, [{"loc": ["query", field], "type": "value_error",
                                   "msg": f"a comma list of at most {IDS_MAX} ids, each in 1..2^63-1"}])
    return [int(p) for p in parts]


SessionDep = Annotated[Session, Depends(session)]
ManagerDep = Annotated[JobManager, Depends(manager)]
JobId = Annotated[int, Path(ge=1, le=ID_MAX, description="a job's id")]
ExperimentId = Annotated[int, Path(ge=1, le=ID_MAX, description="an experiment's id")]
ExperimentFilter = Annotated[int | None, Query(ge=1, le=ID_MAX, description="only this experiment's jobs")]


FilterQuery = Annotated[str | None, Query(max_length=2000, description=(
    'a search in the filter language of docs/api.md "Search", e.g. '
    'algorithm = "fpa" and best_cost < 1.0 and tags.reviewed = "yes"'))]


def where_of(make: Callable[[str], Any], text: str | None) -> Any:
    """The SQL clause of a ``?filter=`` (``store.filters``), or None; a filter that cannot be run is a
    422 on ``filter`` whose message names the offending token."""
    if text is None or not text.strip():
        return None
    try:
        return make(text)
    except FilterError as exc:
        raise HTTPException(422, [{"loc": ["query", "filter"], "type": "value_error", "msg": str(exc)}]) from None
