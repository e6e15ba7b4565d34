"""Request-scoped access to the store and the job manager, and the API-token guard."""

from __future__ import annotations

import hmac
from collections.abc import Iterator
from typing import Annotated

from fastapi import Depends, HTTPException, Request
from sqlalchemy.orm import Session

from quadtune.jobs import JobManager

STATE_CHANGING = {"POST", "PUT", "PATCH", "DELETE"}


def session(request: Request) -> Iterator[Session]:
    with request.app.state.session_factory() as s:
        yield s


def manager(request: Request) -> JobManager:
    return request.app.state.manager


def token_ok(request: Request, token: str | None) -> bool:
    """True when no token is configured, or the request carries it (Bearer or X-API-Token)."""
    if not token:
        return True
    auth = request.headers.get("authorization", "")
    given = auth[7:].strip() if auth.lower().startswith("bearer ") else request.headers.get("x-api-token", "")
    return hmac.compare_digest(given.encode(), token.encode())


def parse_ids(text: str | None, field: str = "jobs") -> list[int] | None:
    if text is None or text == "":
        return None
    try:
        return [int(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise HTTPException(422, [{"loc": ["query", field], "msg": "a comma list of integer ids",
                                   "type": "value_error"}]) from None


SessionDep = Annotated[Session, Depends(session)]
ManagerDep = Annotated[JobManager, Depends(manager)]
