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
from typing import Annotated, Any, Literal

from fastapi import APIRouter, HTTPException, Query, Request
from fastapi.responses import HTMLResponse, Response

from quadtune.api.deps import ID_MAX, parse_ids
from quadtune.api.guards import page_policy
from quadtune.api.models import READ, ViewerInfoPublic, json_responses, responses
from quadtune.errors import NotFound
from quadtune.viewer.source import Selection

router = APIRouter(tags=["viewer"])
ViewerJob = Annotated[int | None, Query(ge=1, le=ID_MAX)]


def _selection(jobs: str | None, job: int | None, scenario: str | None, wind: str | None) -> Selection:
    """The selection a request names. Over REST ``jobs`` is strict, as in /api/compare: junk or an
    id outside 1..2^63-1 is a 422 naming ``jobs`` (``Selection.from_query`` would drop it and
    answer about other jobs; it stays lenient for the viewer's own websocket paths)."""
    parse_ids(jobs)
    sel = Selection.from_query(jobs, scenario, wind)
    if job is not None and job not in sel.jobs:
        sel = Selection((job, *sel.jobs), sel.scenario, sel.wind)
    return sel


def embed_url(host: str, viser_port: int, selection: Selection) -> str:
    """URL of the viser client that opens with ``selection`` (for an iframe or a new tab)."""
    return f"http://{host}:{viser_port}/?websocket=ws://{host}:{viser_port}{selection.to_path()}"


def _missing_jobs(request: Request, sel: Selection) -> tuple[int, ...]:
    """The asked-for job ids the store has no flight of: the viewer cannot show them, and left
    alone it would silently show another job (``resolve`` drops unknown ids)."""
    source = getattr(request.app.state, "viewer_source", None)
    if source is None or not sel.jobs:
        return ()
    known = {int(j["id"]) for j in source.list_jobs()}
    return tuple(j for j in sel.jobs if j not in known)


def _not_found(missing: tuple[int, ...]) -> str:
    """One line naming the ids, worded like the other routers' 404s ("job 42 not found")."""
    return (f"job{'s' if len(missing) > 1 else ''} {', '.join(map(str, missing))} not found"
            " (no such job, or no stored flight)")


def _require_jobs(request: Request, sel: Selection) -> None:
    """``NotFound`` (404) naming every asked-for id the viewer holds no flight of: a REST answer
    about one job must not describe another one."""
    missing = _missing_jobs(request, sel)
    if missing:
        raise NotFound(_not_found(missing))


@router.get("/api/viewer/info", operation_id="get_viewer_info",
            response_model=ViewerInfoPublic, responses=responses(*READ, 404))
def viewer_info(request: Request, jobs: str | None = None, job: ViewerJob = None, scenario: str | None = None,
                wind: str | None = None, tab: str | None = None) -> dict:
    """Whether playback runs, its port, and the iframe URL for a selection (host as requested);
    with ``tab``, also what that /viewer tab shows now (``selection``, null until it connects) and
    the server's ``instance`` (changes on restart)."""
    handle = getattr(request.app.state, "viewer", None)
    sel = _selection(jobs, job, scenario, wind)
    _require_jobs(request, sel)
    if handle is None:
        return {"enabled": False, "port": None, "url": None, "embed_url": None, "selection_path": sel.to_path(),
                "instance": None, "selection": None}
    host = request.url.hostname or "127.0.0.1"
    current = handle.selection_of(tab) if tab else None
    return {"enabled": True, "port": handle.port, "url": f"http://{host}:{handle.port}",
            "embed_url": embed_url(host, handle.port, sel), "selection_path": sel.to_path(),
            "instance": handle.instance,
            "selection": None if current is None else {
                "jobs": list(current.jobs), "scenario": current.scenario, "wind": current.wind}}


_PAGE = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width, initial-scale=1">
<title>quadtune 3-D playback</title><link rel="icon" href="data:,">
<style>
html,body{{margin:0;height:100%;font-family:system-ui,sans-serif}}
body{{display:flex;flex-direction:column}}
header{{padding:6px 12px;background:#1f2937;color:#f9fafb;display:flex;flex-wrap:wrap;gap:4px 16px;align-items:center}}
header a{{color:#93c5fd}} main{{position:relative;flex:1;min-height:0}}
iframe{{border:0;width:100%;height:100%;display:block}} .off{{padding:24px}}
.warn{{color:#fca5a5;font-weight:600}}
@media (prefers-color-scheme: dark){{body{{background:#0d1117;color:#e6edf3}}}}
</style></head><body>
<header><strong>3-D playback</strong><span id="sel">{summary}</span>{warning}
<a id="export-viser" href="{export}&amp;format=viser">download .viser</a>
<a id="export-html" href="{export}&amp;format=html">download offline page</a>
<a id="to-dashboard" href="/" target="_top">dashboard</a><span id="conn" class="warn" role="status"></span></header>
<main>{body}</main>
<script>
// The viser client inside the iframe does not retry its websocket while the iframe lacks focus,
// so after a service restart this page reloads it: /api/viewer/info's "instance" changes with
// every server process. The same poll reads what the tab shows now (choices made inside the
// viewer) and keeps the header and export links in step with it.
const cfg = {cfg};
const POLL_MS = 2000;
if (cfg.port) {{
  const tab = Math.random().toString(36).slice(2, 12).replace(/[^a-z0-9]/g, "") || "tab";
  const frame = document.getElementById("viser");
  const status = document.getElementById("conn");
  let port = cfg.port;
  let instance = null;
  let down = false;
  const url = (path) => {{
    const host = window.location.hostname;
    return "http://" + host + ":" + port + "/?websocket=ws://" + host + ":" + port + path;
  }};
  const load = () => {{
    frame.src = url(cfg.path + "/" + tab);
    document.getElementById("open-tab").href = url(cfg.path);
  }};
  const show = (sel) => {{
    const jobs = sel.jobs.join(",");
    document.getElementById("sel").textContent = "jobs " + (sel.jobs.join(", ") || "(none)") + " · " +
      (sel.scenario || "(no scenario)") + " · wind " + (sel.wind ? "on" : "off");
    const q = "/api/viewer/export?jobs=" + jobs + "&scenario=" + encodeURIComponent(sel.scenario || "") +
      "&wind=" + (sel.wind ? 1 : 0);
    document.getElementById("export-viser").href = q + "&format=viser";
    document.getElementById("export-html").href = q + "&format=html";
  }};
  const poll = async () => {{
    let info;
    try {{
      const r = await fetch("/api/viewer/info?tab=" + tab, {{ cache: "no-store" }});
      info = await r.json();
    }} catch (err) {{
      down = true;
      status.textContent = "service unreachable: the view reconnects by itself";
      return;
    }}
    if (!info.enabled) return;
    if ((instance !== null && info.instance !== instance) || (down && info.selection === null)) {{
      port = info.port;
      load();
    }}
    instance = info.instance;
    down = false;
    status.textContent = "";
    if (info.selection) show(info.selection);
  }};
  load();
  setInterval(poll, POLL_MS);
  poll();
}}
</script></body></html>"""


#: /viewer's 404 is its own page (a browser opens it, the dashboard embeds it): it says which job it lacks.
PAGE_NOT_FOUND: dict[int | str, dict[str, Any]] = {404: {
    "content": {"text/html": {"schema": {"type": "string"}}},
    "description": "none of the jobs asked for has a stored flight: a page naming them"}}


@router.get("/viewer", operation_id="get_viewer_page",
            response_class=HTMLResponse, responses={**json_responses(*READ), **PAGE_NOT_FOUND})
def viewer_page(request: Request, jobs: str | None = None, job: ViewerJob = None, scenario: str | None = None,
                wind: str | None = None) -> HTMLResponse:
    """The page dashboard links open: the viser client in an iframe with the selection made.
    Ids are looked up with or without the viewer running (``--no-viewer`` too): none found is a
    404 page naming them; some found shows those with a warning naming the rest."""
    handle = getattr(request.app.state, "viewer", None)
    sel = _selection(jobs, job, scenario, wind)
    missing = _missing_jobs(request, sel)
    found = tuple(j for j in sel.jobs if j not in missing)
    warning = ""
    names = html.escape(", ".join(map(str, missing)))
    if missing:
        warning = (f"<span class='warn' id='not-found' role='alert'>not found: job {names}"
                   " (no such job, or no stored flight)</span>")
    if missing and not found:
        body = (f"<p class='off' id='not-found-text'>No job {names} with a stored flight. "
                "<a href='/#/jobs' target='_top'>Choose one on the jobs page.</a></p>")
        page = _PAGE.format(summary="", warning=warning, export="/api/viewer/export?", body=body,
                            cfg=json.dumps({"port": None, "path": sel.to_path()}))
        return HTMLResponse(page, status_code=404, headers={"Content-Security-Policy": page_policy(page)})
    summary = (f"jobs {', '.join(map(str, sel.jobs)) or '(newest)'} · {sel.scenario or '(first scenario)'}"
               f" · wind {'on' if sel.wind else 'off'}")
    # the export links name only the jobs found: the export answers 404 for any other
    query = f"jobs={','.join(map(str, found))}&scenario={sel.scenario or ''}&wind={int(sel.wind)}"
    if handle is None:
        body = "<p class='off'>3-D playback is off on this server (started with --no-viewer).</p>"
        cfg = {"port": None, "path": sel.to_path()}
    else:
        body = ("<iframe id='viser' title='viser 3-D playback' allow='fullscreen'></iframe>"
                "<a id='open-tab' style='position:absolute;right:8px;bottom:8px' target='_blank'>open in a tab</a>")
        cfg = {"port": handle.port, "path": sel.to_path()}
    page = _PAGE.format(summary=html.escape(summary), warning=warning,
                        export=html.escape("/api/viewer/export?" + query), body=body,
                        cfg=json.dumps(cfg).replace("</", "<\\/"))
    # its script (hash allowed) frames the viser client on this host's playback port
    name = request.url.hostname or "127.0.0.1"
    frames = () if handle is None else (f"http://{f'[{name}]' if ':' in name else name}:{handle.port}",)
    return HTMLResponse(page, headers={"Content-Security-Policy": page_policy(page, frames=frames)})


EXPORT_TYPES: dict[int | str, dict[str, Any]] = {200: {
    "content": {"application/octet-stream": {"schema": {"type": "string", "format": "binary"}},
                "text/html": {"schema": {"type": "string"}}},
    "description": "a .viser recording, or its standalone HTML page"}}


@router.get("/api/viewer/export", operation_id="export_viewer_playback",
            response_class=Response, responses={**EXPORT_TYPES, **responses(*READ, 404)})
def viewer_export(request: Request, jobs: str | None = None, job: ViewerJob = None,
                  scenario: str = Query(..., min_length=1), wind: str | None = None,
                  format: Literal["viser", "html"] = "viser") -> Response:  # query name
    """A recorded playback of the selection that opens without a server: viser's ``.viser`` file
    (open it with viser's client ``?playbackPath=``) or its standalone HTML page."""
    source = getattr(request.app.state, "viewer_source", None)
    if source is None:
        raise HTTPException(503, "no trajectory source configured")
    sel = _selection(jobs, job, scenario, wind)
    if not sel.jobs:
        raise HTTPException(422, [{"loc": ["query", "job"], "msg": "give job or jobs", "type": "value_error"}])
    _require_jobs(request, sel)  # not a recording of the other jobs only
    try:
        from quadtune.viewer.export import export_playback  # viser loads on the first export, not at start-up

        data = export_playback(source, sel, fmt=format)
    except LookupError as exc:  # the jobs have flights, but none of this scenario and wind
        raise NotFound(str(exc)) from exc
    scen = re.sub(r"[^A-Za-z0-9_.-]", "_", sel.scenario or "")
    name = f"quadtune-jobs{'-'.join(map(str, sel.jobs))}-{scen}-wind{int(sel.wind)}.{format}"
    media = "text/html; charset=utf-8" if format == "html" else "application/octet-stream"
    return Response(data, media_type=media, headers={"Content-Disposition": f'attachment; filename="{name}"'})
