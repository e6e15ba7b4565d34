"""``/api/events``: server-sent events (``job``, ``progress``, ``deleted``) for live dashboards."""

from __future__ import annotations

import asyncio
from typing import Annotated

from fastapi import APIRouter, Query, Request
from fastapi.responses import StreamingResponse

from quadtune.api.deps import ID_MAX
from quadtune.api.models import READ, responses
from quadtune.jobs.events import CLOSED, sse_json  # noqa: F401  (sse_json: the encoding's public home here)

router = APIRouter(prefix="/api", tags=["events"])
KEEPALIVE_S = 15.0
# comment lines of the stream (EventSource ignores them): the first tells a client it is subscribed
# (events published from then on reach it), the other keeps idle connections and proxies open
CONNECTED = ": connected"
KEEPALIVE = ": keep-alive"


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
                    event = await asyncio.wait_for(sub.queue.get(), timeout=KEEPALIVE_S)
                except TimeoutError:
                    if await request.is_disconnected():
                        return
                    yield KEEPALIVE + "\n\n"
                    continue
                if event.kind == CLOSED:  # the server is stopping
                    return
                yield event.frame
        finally:
            bus.unsubscribe(sub)

    headers = {"Cache-Control": "no-cache", "X-Accel-Buffering": "no"}
    return StreamingResponse(stream(), media_type="text/event-stream", headers=headers)
