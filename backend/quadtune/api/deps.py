"""Request-scoped access to the store and the job manager (the API token is checked in ``guards``)."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Annotated

from fastapi import Depends, HTTPException, Path, Query, Request
from sqlalchemy.orm import Session

from quadtune.jobs import JobManager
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
