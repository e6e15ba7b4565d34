"""docs/api.md cannot drift from the service: every operation of the OpenAPI schema, every query
parameter, every field of every request and response model, every event kind and comment line of
the SSE stream must be named in it. A route, field or event added without its documentation fails
here, with the list of what is missing.

"Named" is literal: an operation as ``METHOD /path`` (a path parameter may be named differently,
``{id}`` for ``{job_id}``), a field or parameter as `` `name` ``, ``"name"`` or ``name=``, an
event as ``event: kind``. The schema is the app's own (built in-process over a fresh store).
"""

from __future__ import annotations

import json
import re
import threading
from pathlib import Path

import httpx
import pytest

from quadtune.api import Settings, create_app
from quadtune.api.routers.events import CONNECTED, KEEPALIVE
from quadtune.jobs.events import EventKind

DOC = (Path(__file__).resolve().parents[1] / "docs" / "api.md").read_text()
METHODS = ("get", "post", "put", "patch", "delete")


@pytest.fixture(scope="module")
def schema(tmp_path_factory) -> dict:
    return create_app(Settings(data_dir=tmp_path_factory.mktemp("docs"), viewer=False)).openapi()


def _operations(schema: dict):
    """(METHOD, path, operation); a path parameter with an enum yields one path per value."""
    for path, item in schema["paths"].items():
        for method in METHODS:
            if method not in item:
                continue
            paths = [path]
            for prm in item[method].get("parameters", []):
                values = prm["in"] == "path" and prm.get("schema", {}).get("enum")
                if values:
                    paths = [p.replace("{" + prm["name"] + "}", str(v)) for p in paths for v in values]
            for p in paths:
                yield method.upper(), p, item[method]


def _path_pattern(method: str, path: str) -> re.Pattern:
    """``GET /api/jobs/{job_id}`` matches ``GET /api/jobs/{id}`` and not ``GET /api/jobs/{id}/x``."""
    parts = [r"\{[^}/]+\}" if re.fullmatch(r"\{[^}]+\}", p) else re.escape(p) for p in path.split("/")]
    return re.compile(re.escape(method) + " " + "/".join(parts) + r"(?![\w/{.-])")


def _named(name: str) -> bool:
    return any(s in DOC for s in (f"`{name}`", f'"{name}"', f"{name}=", f"`{name}=")) or bool(
        re.search(rf"[`\"{{,]\s*{re.escape(name)}\s*[,:}}`\"]", DOC))


def test_every_operation_is_documented(schema):
    missing = [f"{m} {p}" for m, p, _ in _operations(schema) if not _path_pattern(m, p).search(DOC)]
    assert not missing, f"docs/api.md does not document {missing}"


def test_every_query_parameter_is_documented(schema):
    missing = sorted({f"{m} {p}: {prm['name']}" for m, p, op in _operations(schema)
                      for prm in op.get("parameters", []) if prm["in"] == "query" and not _named(prm["name"])})
    assert not missing, f"docs/api.md does not name these query parameters: {missing}"


def test_every_field_of_every_model_is_documented(schema):
    missing = sorted({f"{model}.{field}" for model, body in schema["components"]["schemas"].items()
                      for field in body.get("properties", {}) if not _named(field)})
    assert not missing, f"docs/api.md does not name these fields: {missing}"


def test_every_event_and_comment_of_the_stream_is_documented():
    missing = [f"event: {k.value}" for k in EventKind if f"event: {k.value}" not in DOC]
    missing += [c for c in (CONNECTED, KEEPALIVE) if f"`{c}`" not in DOC]
    assert not missing, f"docs/api.md does not document {missing}"


def test_the_checks_can_fail():
    """The matchers are not vacuous: an unknown route, field or event is reported."""
    assert not _path_pattern("GET", "/api/nothing/{x}").search(DOC)
    assert not _path_pattern("GET", "/api/jobs/{job_id}/nothing").search(DOC)
    assert _path_pattern("GET", "/api/jobs/{job_id}").search(DOC)
    assert not _named("no_such_field_anywhere")
    assert "event: nothing" not in DOC


# -- what docs/api.md says, against the real service (one worker) ----------------------------------

TINY = {"algorithm": "random", "scenario": "step", "population": 4, "iterations": 1}


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    from tests.support.live_server import live_server

    with live_server(tmp_path_factory.mktemp("api-docs"), workers=1) as srv:
        yield srv


def _events_until(url: str, ready: threading.Event, sink: list, stop_when) -> None:
    """Read /api/events into ``sink`` as (kind, data) — the comment lines as (comment, None) — until
    ``stop_when(kind, data)``; ``ready`` is set at the stream's first line."""
    with httpx.Client(timeout=httpx.Timeout(60, read=60)) as c, c.stream("GET", f"{url}/api/events") as r:
        kind = None
        for line in r.iter_lines():
            if line.startswith(":"):
                sink.append((line, None))
                ready.set()
            elif line.startswith("event: "):
                kind = line[7:]
            elif line.startswith("data: "):
                sink.append((kind, json.loads(line[6:])))
                if stop_when(kind, sink[-1][1]):
                    return


def test_a_cancel_is_one_cancelled_event_and_the_stream_opens_with_connected(server, client):
    from tests.support.live_server import wait_job

    long = client.post("/api/jobs", json={**TINY, "algorithm": "pso", "population": 40, "iterations": 2000}).json()
    wait_job(client, long["id"], {"running"})
    sink: list = []
    ready = threading.Event()
    after: dict = {}
    reader = threading.Thread(target=_events_until, args=(server.url, ready, sink, lambda k, d: (
        k == "job" and d["id"] == after.get("id") and d["status"] == "succeeded")), daemon=True)
    reader.start()
    assert ready.wait(30)
    assert client.post(f"/api/jobs/{long['id']}/cancel").json()["status"] == "cancelled"
    # one worker: the next job runs only after the cancelled job's worker stopped and said so
    after.update(client.post("/api/jobs", json=TINY).json())
    reader.join(90)
    assert not reader.is_alive(), sink
    assert sink[0] == (CONNECTED, None)
    cancelled = [d for k, d in sink if k == "job" and d["id"] == long["id"] and d["status"] == "cancelled"]
    assert len(cancelled) == 1, sink


def test_the_shapes_docs_api_md_gives(client):
    meta = client.get("/api/meta").json()
    assert set(meta["scenario_durations"]) == set(meta["scenarios"]) and meta["scenario_durations"]["waypoints"] == 20.0
    exp = client.post("/api/experiments", json={"algorithms": ["random"], "seeds": [0], "population": 4,
                                                "iterations": 1}).json()
    assert len(exp["jobs"]) == 1 and len(client.get(f"/api/experiments/{exp['id']}").json()["jobs"]) == 1
    listed = client.get("/api/experiments").json()
    assert listed and all("jobs" not in e for e in listed)  # not "jobs": null
    job = client.post("/api/jobs", json={**TINY, "wind_seeds": [1, 2]}).json()
    client.patch(f"/api/jobs/{job['id']}", json={"tags": ["a", "b"]})
    row = client.get("/api/export/jobs.json", params={"jobs": job["id"]}).json()[0]
    assert row["wind_seeds"] == [1, 2] and row["tags"] == ["a", "b"]
    csv_text = client.get("/api/export/jobs.csv", params={"jobs": job["id"]}).text
    assert ",1 2," in csv_text and '"a, b"' in csv_text
