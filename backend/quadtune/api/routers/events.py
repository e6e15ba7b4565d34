"""``/api/events``: server-sent events (``job``, ``progress``, ``deleted``) for live dashboards."""

from __future__ import annotations

import asyncio
import json

from fastapi import APIRouter, Request
from fastapi.responses import StreamingResponse

router = APIRouter(prefix="/api", tags=["events"])
KEEPALIVE_S = 15.0


@router.get("/events")
async def events(request: Request, job_id: int | None = None) -> StreamingResponse:
    bus = request.app.state.manager.events
    sub = bus.subscribe(job_id)

    async def stream():
        try:
            yield ": connected\n\n"
            while True:
                try:
                    kind, data = await asyncio.wait_for(sub.queue.get(), timeout=KEEPALIVE_S)
                except TimeoutError:
                    if await request.is_disconnected():
                        return
                    yield ": keep-alive\n\n"
                    continue
                yield f"event: {kind}\ndata: {json.dumps(data)}\n\n"
        finally:
            bus.unsubscribe(sub)

    headers = {"Cache-Control": "no-cache", "X-Accel-Buffering": "no"}
    return StreamingResponse(stream(), media_type="text/event-stream", headers=headers)
