"""``/api/events``: server-sent events (``job``, ``progress``, ``deleted``) for live dashboards."""

from __future__ import annotations

import asyncio
import json
import math
from typing import Annotated

from fastapi import APIRouter, Query, Request
from fastapi.responses import StreamingResponse

from quadtune.api.deps import ID_MAX
from quadtune.api.models import READ, responses
from quadtune.jobs.events import CLOSED

router = APIRouter(prefix="/api", tags=["events"])
KEEPALIVE_S = 15.0
# comment lines of the stream (EventSource ignores them): the first tells a client it is subscribed
# (events published from then on reach it), the other keeps idle connections and proxies open
CONNECTED = ": connected"
KEEPALIVE = ": keep-alive"


def _finite(value):
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    return value


def sse_json(data) -> str:
    """Strict JSON for an event's data: a non-finite number (a diverged mean cost) becomes ``null``,
    never the bare ``NaN`` that ``JSON.parse`` rejects."""
    return json.dumps(_finite(data), allow_nan=False)


EVENT_STREAM: dict[int | str, dict] = {200: {
    "content": {"text/event-stream": {"schema": {"type": "string"}}},
    "description": "server-sent events: `job`, `progress`, `deleted`, `robustness`, `crosscheck` (docs/api.md)"}}


@router.get("/events", operation_id="stream_events",
            response_class=StreamingResponse, responses={**EVENT_STREAM, **responses(*READ)})
async def events(request: Request, job_id: Annotated[int | None, Query(ge=1, le=ID_MAX)] = None) -> StreamingResponse:
    bus = request.app.state.manager.events
    sub = bus.subscribe(job_id)

    async def stream():
        try:
            yield CONNECTED + "\n\n"
            while True:
                try:
                    kind, data = await asyncio.wait_for(sub.queue.get(), timeout=KEEPALIVE_S)
                except TimeoutError:
                    if await request.is_disconnected():
                        return
                    yield KEEPALIVE + "\n\n"
                    continue
                if kind == CLOSED:  # the server is stopping
                    return
                yield f"event: {kind}\ndata: {sse_json(data)}\n\n"
        finally:
            bus.unsubscribe(sub)

    headers = {"Cache-Control": "no-cache", "X-Accel-Buffering": "no"}
    return StreamingResponse(stream(), media_type="text/event-stream", headers=headers)
