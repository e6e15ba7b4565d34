"""FastAPI routes of the playback: the link target ``/viewer``, embedding info and exports.

The service includes ``router`` and sets ``app.state.viewer`` (a :class:`ViewerHandle`, or None
with ``--no-viewer``) and ``app.state.viewer_source`` (the store's ViewerSource).

How a link's selection reaches the 3-D view: ``/viewer?jobs=1,2&scenario=lemniscate&wind=0``
returns a small page (no CDN, no script libraries) holding an iframe on the viser port of the
same host, ``http://HOST:VPORT/?websocket=ws://HOST:VPORT/select/1,2/lemniscate/0``. viser's
client opens its websocket at exactly that URL; the viewer reads the handshake path of each new
connection and builds that tab's scene for the selection (see :mod:`quadtune.viewer.server`). The
host is taken from the browser's own ``location.hostname``, so the link works from other machines
as long as the viser port is reachable there too. Dashboards that embed the view themselves can
ask ``GET /api/viewer/info`` for the same iframe URL.
"""

from __future__ import annotations

import html
import json
import re
from typing import Literal

from fastapi import APIRouter, HTTPException, Query, Request
from fastapi.responses import HTMLResponse, Response

from quadtune.viewer.export import export_playback
from quadtune.viewer.source import Selection

router = APIRouter(tags=["viewer"])


def _selection(jobs: str | None, job: int | None, scenario: str | None, wind: str | None) -> Selection:
    sel = Selection.from_query(jobs, scenario, wind)
    if job is not None and job not in sel.jobs:
        sel = Selection((job, *sel.jobs), sel.scenario, sel.wind)
    return sel


def embed_url(host: str, viser_port: int, selection: Selection) -> str:
    """URL of the viser client that opens with ``selection`` (for an iframe or a new tab)."""
    return f"http://{host}:{viser_port}/?websocket=ws://{host}:{viser_port}{selection.to_path()}"


@router.get("/api/viewer/info")
def viewer_info(request: Request, jobs: str | None = None, job: int | None = None, scenario: str | None = None,
                wind: str | None = None) -> dict:
    """Whether playback runs, its port, and the iframe URL for a selection (host as requested)."""
    handle = getattr(request.app.state, "viewer", None)
    sel = _selection(jobs, job, scenario, wind)
    if handle is None:
        return {"enabled": False, "port": None, "url": None, "embed_url": None, "selection_path": sel.to_path()}
    host = request.url.hostname or "127.0.0.1"
    return {"enabled": True, "port": handle.port, "url": f"http://{host}:{handle.port}",
            "embed_url": embed_url(host, handle.port, sel), "selection_path": sel.to_path()}


_PAGE = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>quadtune 3-D playback</title><link rel="icon" href="data:,">
<style>
html,body{{margin:0;height:100%;font-family:system-ui,sans-serif}}
header{{padding:6px 12px;background:#1f2937;color:#f9fafb;display:flex;gap:16px;align-items:center}}
header a{{color:#93c5fd}} main{{position:absolute;top:36px;bottom:0;left:0;right:0}}
iframe{{border:0;width:100%;height:100%}} .off{{padding:24px}}
</style></head><body>
<header><strong>3-D playback</strong><span id="sel">{summary}</span>
<a id="export-viser" href="{export}&amp;format=viser">download .viser</a>
<a id="export-html" href="{export}&amp;format=html">download offline page</a>
<a href="/">dashboard</a></header>
<main>{body}</main>
<script>
const cfg = {cfg};
if (cfg.port) {{
  const host = window.location.hostname;
  const src = "http://" + host + ":" + cfg.port + "/?websocket=ws://" + host + ":" + cfg.port + cfg.path;
  const frame = document.getElementById("viser");
  frame.src = src;
  document.getElementById("open-tab").href = src;
}}
</script></body></html>"""


@router.get("/viewer", response_class=HTMLResponse)
def viewer_page(request: Request, jobs: str | None = None, job: int | None = None, scenario: str | None = None,
                wind: str | None = None) -> HTMLResponse:
    """The page dashboard links open: the viser client in an iframe with the selection made."""
    handle = getattr(request.app.state, "viewer", None)
    sel = _selection(jobs, job, scenario, wind)
    summary = (f"jobs {', '.join(map(str, sel.jobs)) or '(newest)'} · {sel.scenario or '(first scenario)'}"
               f" · wind {'on' if sel.wind else 'off'}")
    query = f"jobs={','.join(map(str, sel.jobs))}&scenario={sel.scenario or ''}&wind={int(sel.wind)}"
    if handle is None:
        body = "<p class='off'>3-D playback is off on this server (started with --no-viewer).</p>"
        cfg = {"port": None, "path": sel.to_path()}
    else:
        body = ("<iframe id='viser' title='viser 3-D playback' allow='fullscreen'></iframe>"
                "<a id='open-tab' style='position:absolute;right:8px;bottom:8px' target='_blank'>open in a tab</a>")
        cfg = {"port": handle.port, "path": sel.to_path()}
    page = _PAGE.format(summary=html.escape(summary), export=html.escape("/api/viewer/export?" + query),
                        body=body, cfg=json.dumps(cfg).replace("</", "<\\/"))
    return HTMLResponse(page)


@router.get("/api/viewer/export")
def viewer_export(request: Request, jobs: str | None = None, job: int | None = None,
                  scenario: str = Query(..., min_length=1), wind: str | None = None,
                  format: Literal["viser", "html"] = "viser") -> Response:  # noqa: A002 - query name
    """A recorded playback of the selection that opens without a server: viser's ``.viser`` file
    (open it with viser's client ``?playbackPath=``) or its standalone HTML page."""
    source = getattr(request.app.state, "viewer_source", None)
    if source is None:
        raise HTTPException(503, "no trajectory source configured")
    sel = _selection(jobs, job, scenario, wind)
    if not sel.jobs:
        raise HTTPException(422, [{"loc": ["query", "job"], "msg": "give job or jobs", "type": "value_error"}])
    try:
        data = export_playback(source, sel, fmt=format)
    except LookupError as exc:
        raise HTTPException(404, str(exc)) from exc
    scen = re.sub(r"[^A-Za-z0-9_.-]", "_", sel.scenario or "")
    name = f"quadtune-jobs{'-'.join(map(str, sel.jobs))}-{scen}-wind{int(sel.wind)}.{format}"
    media = "text/html; charset=utf-8" if format == "html" else "application/octet-stream"
    return Response(data, media_type=media, headers={"Content-Disposition": f'attachment; filename="{name}"'})
