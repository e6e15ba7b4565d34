"""Hostile-but-honest inputs against the real service (issue 9): every bad request is a 4xx whose
body is valid JSON naming the field, and nothing broken is stored — the job list, the exports and
the event stream keep working afterwards."""

from __future__ import annotations

import json
import socket
import time

import httpx
import pytest

from quadtune.api.routers.events import sse_json
from tests.support.live_server import live_server

TINY = {"algorithm": "random", "scenario": "step", "population": 4, "iterations": 1, "seed": 0}
JSON = {"content-type": "application/json"}
N18 = 18
CONNECTIONS = 16  # the module's server's connection cap (the smallest the service allows)


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    env = {"QUADTUNE_HEADER_TIMEOUT_S": "2", "QUADTUNE_LIMIT_CONCURRENCY": str(CONNECTIONS)}
    with live_server(tmp_path_factory.mktemp("hardening"), workers=1, env=env) as srv:
        yield srv


def _post_raw(client, path: str, text: str, headers=JSON) -> httpx.Response:
    return client.post(path, content=text.encode(), headers=headers)


def _assert_422(r: httpx.Response, field: str) -> None:
    assert r.status_code == 422, r.text
    detail = json.loads(r.text, parse_constant=lambda c: pytest.fail(f"bare {c} in a 422 body"))["detail"]
    locs = [e["loc"] for e in detail]
    assert any(field in loc for loc in locs), locs


def _total(client) -> int:
    return client.get("/api/jobs").json()["total"]


STRICT_AND_FINITE = [
    ('"population": "10"', "population"),
    ('"population": 10.0', "population"),
    ('"duration": true', "duration"),
    ('"seed": "3"', "seed"),
    ('"alpha": NaN', "alpha"),
    ('"alpha": Infinity', "alpha"),
    ('"alpha": 1e400', "alpha"),
    ('"duration": NaN', "duration"),
    ('"duration": -Infinity', "duration"),
    ('"population": 1e400', "population"),
    ('"population": NaN', "population"),
    ('"hyper": {"w": NaN}', "hyper"),
    ('"hyper": {"w": 1e400}', "hyper"),
    ('"hyper": {"w": 1e300}', "hyper"),  # finite but far outside PSO's range
    ('"hyper": {"w": "fast"}', "hyper"),
    ('"wind_seeds": [-1]', "wind_seeds"),
    ('"wind_seeds": [1.5]', "wind_seeds"),
    ('"wind_seeds": [3, 1, 3]', "wind_seeds"),
    (f'"lower": [NaN{", 0" * (N18 - 1)}]', "lower"),  # one side only: NaN is refused
    (f'"lower": [100{", 0" * (N18 - 1)}]', "upper"),  # one side only: above the default upper bound
    (f'"upper": [-1{", 10" * (N18 - 1)}]', "upper"),
    (f'"upper": [Infinity{", 10" * (N18 - 1)}]', "upper"),
    (f'"lower": [-1e400{", 0" * (N18 - 1)}]', "lower"),
    ('"experiment_id": 9223372036854775808', "experiment_id"),
    ('"algorithm": 3', "algorithm"),
    ('"require_stable": "yes"', "require_stable"),
    ('"require_stable": 1', "require_stable"),
    ('"min_phase_margin_deg": -1', "min_phase_margin_deg"),
    ('"min_phase_margin_deg": 120', "min_phase_margin_deg"),
    ('"min_gain_margin_db": NaN', "min_gain_margin_db"),
]


def test_stability_aware_tuning_is_stored_in_the_job_config(client):
    """The default is on; the opt-out and the floors travel to the job record's config."""
    on = client.post("/api/jobs", json=TINY).json()["config"]
    assert on["require_stable"] is True and on["min_gain_margin_db"] is None
    off = client.post("/api/jobs", json={**TINY, "require_stable": False, "min_phase_margin_deg": 30}).json()
    assert off["config"]["require_stable"] is False and off["config"]["min_phase_margin_deg"] == 30.0


@pytest.mark.parametrize("fragment,field", STRICT_AND_FINITE)
def test_strict_types_and_finite_numbers(client, fragment, field):
    body = json.dumps({**TINY, "algorithm": "pso"})[:-1] + ", " + fragment + "}"
    before = _total(client)
    _assert_422(_post_raw(client, "/api/jobs", body), field)
    assert _total(client) == before


SCENARIOS = [
    {"type": "circle", "radius": None},
    {"type": "circle", "radius": "big"},
    {"type": "circle", "radius": {"a": {"b": {"c": [1]}}}},
    {"type": "circle", "radius": 1e9},
    {"type": "step", "target": [1, 2]},
    {"type": "step", "target": [1, 2, 3, 4]},
    {"type": "step", "target": "up"},
    {"type": "waypoints", "times": [0, 1], "points": [[0, 0, 1], [1, 1]]},
    {"type": "waypoints", "times": [0, 1], "points": [[0, 0, 1], [1, 1, 1]], "extra": 1},
    {"type": "moon"},
    {"radius": 1},
]


@pytest.mark.parametrize("spec", SCENARIOS, ids=[json.dumps(s)[:40] for s in SCENARIOS])
def test_scenario_specs_checked_at_submission(client, spec):
    before = _total(client)
    _assert_422(client.post("/api/jobs", json={**TINY, "scenario": spec}), "scenario")
    _assert_422(client.post("/api/jobs", json={**TINY, "scenarios": ["step", spec]}), "scenarios")
    _assert_422(client.post("/api/experiments", json={"algorithms": ["random"], "population": 4, "iterations": 1,
                                                      "scenarios": [spec]}), "scenarios")
    assert _total(client) == before


def test_non_finite_scenario_values_and_deep_nesting(client):
    """NaN inside a spec (which json.dumps cannot even write) and nesting deep enough to break a
    recursive encoder: both a 4xx, never stored."""
    before = _total(client)
    for text in ('{"scenario": {"type": "step", "target": [1, NaN, 1]}}',
                 '{"scenario": {"type": "waypoints", "times": [0, 5], "points": [[0, 0, 1], [1, Infinity, 1]]}}'):
        _assert_422(_post_raw(client, "/api/jobs", text), "scenario")
    nested = '{"scenario": {"type": "circle", "radius": ' + "[" * 800 + "]" * 800 + "}}"
    _assert_422(_post_raw(client, "/api/jobs", nested), "scenario")
    very = '{"scenario": {"type": "circle", "radius": ' + "[" * 100_000 + "]" * 100_000 + "}}"
    assert _post_raw(client, "/api/jobs", very).status_code in (400, 413, 422)
    assert _total(client) == before
    assert client.get("/api/jobs").status_code == 200


def test_flight_second_budget(client):
    """A long waypoint course and robust tuning multiply the cost: the cap is on flight-seconds."""
    meta = client.get("/api/meta").json()
    cap = meta["limits"]["flight_seconds_max"]
    before = _total(client)
    course = {"type": "waypoints", "times": [0, 1000], "points": [[0, 0, 1], [1, 1, 1]]}
    _assert_422(client.post("/api/jobs", json={**TINY, "scenario": course, "population": 200, "iterations": 300}),
                "iterations")
    robust = {**TINY, "scenario": "circle", "population": 200, "iterations": 300, "wind_seeds": list(range(10))}
    assert 200 * 300 * 30 * 10 > cap
    _assert_422(client.post("/api/jobs", json=robust), "iterations")
    _assert_422(client.post("/api/experiments", json={"algorithms": ["random"], "scenarios": [course],
                                                      "population": 200, "iterations": 300}), "iterations")
    assert _total(client) == before


def test_ids_beyond_sqlite_integers(client):
    big = 2**63
    for path in (f"/api/jobs/{big}", f"/api/jobs/{big}/convergence", f"/api/jobs/{big}/evaluations",
                 f"/api/jobs/{big}/trajectory", f"/api/experiments/{big}", f"/api/experiments/{big}/comparison",
                 f"/api/jobs?experiment_id={big}", f"/api/compare?jobs={big}", f"/api/export/jobs.json?jobs={big}",
                 f"/api/export/jobs.csv?experiment_id={big}", f"/api/jobs/{2**70}", "/api/jobs/-1"):
        r = client.get(path)
        assert r.status_code in (404, 422), (path, r.status_code, r.text)
    for path in (f"/api/jobs/{big}/cancel", f"/api/jobs/{big}/retry"):
        assert client.post(path).status_code in (404, 422), path
    assert client.delete(f"/api/jobs/{big}").status_code in (404, 422)
    assert client.delete(f"/api/experiments/{big}").status_code in (404, 422)


def _int_params(op: dict) -> list[tuple[str, str]]:
    """(name, where) of an operation's integer parameters and its id-list strings (``jobs``)."""
    out = []
    for prm in op.get("parameters", []):
        schema = prm["schema"]
        types = {schema.get("type"), *(a.get("type") for a in schema.get("anyOf", []))}
        if "integer" in types or prm["name"] == "jobs":
            out.append((prm["name"], prm["in"]))
    return out


def test_every_id_parameter_refuses_beyond_sqlite_integers(client):
    """Every operation of /openapi.json, each integer (or id-list) parameter in turn set to 2^63
    (one past SQLite's INTEGER): a 404 or 422, never a 500 — new routes are covered as they come."""
    big = 2**63
    fill = {"kind": "jobs", "fmt": "json"}  # the export's string path parameters
    tried = 0
    for path, ops in client.get("/openapi.json").json()["paths"].items():
        for method, op in ops.items():
            for name, where in _int_params(op):
                values = {n: (big if n == name else 1) for n, w in _int_params(op) if w == "path"}
                url = path.format(**{**fill, **values})
                params = {name: str(big)} if where == "query" else {}
                body = {"json": {}} if "requestBody" in op else {}
                with client.stream(method.upper(), url, params=params, **body) as r:  # /api/events streams
                    assert r.status_code in (404, 422), (method, url, params, r.status_code, r.read())
                tried += 1
    assert tried >= 25, tried


def test_viewer_routes_name_an_unknown_job(client):
    """The viewer's routes look the ids up even with --no-viewer: a 404 naming the job, as JSON
    over REST and as a page that says so where a browser (or the job page's iframe) opens it."""
    for path, params in [("/api/viewer/info", {"job": 424242}),
                         ("/api/viewer/info", {"jobs": "424242", "scenario": "circle"}),
                         ("/api/viewer/export", {"job": 424242, "scenario": "circle", "format": "html"})]:
        r = client.get(path, params=params)
        assert r.status_code == 404 and r.json() == {
            "detail": "job 424242 not found (no such job, or no stored flight)"}, (path, r.status_code, r.text)
    page = client.get("/viewer", params={"jobs": 424242, "scenario": "circle", "wind": 0})
    assert page.status_code == 404 and page.headers["content-type"].startswith("text/html")
    assert "No job 424242 with a stored flight" in page.text and "jobs page" in page.text


def test_exports_name_an_unknown_experiment_or_job(client):
    """An export of an experiment or jobs the store does not have is a 404 naming them, as
    /api/compare answers, not a 200 with an empty file that looks like "no results yet"."""
    for kind in ("jobs.csv", "convergence.json", "metrics.csv"):
        r = client.get(f"/api/export/{kind}", params={"experiment_id": 424242})
        assert r.status_code == 404 and r.json() == {"detail": "experiment 424242 not found"}, (kind, r.text)
        r = client.get(f"/api/export/{kind}", params={"jobs": "424242,424243"})
        assert r.status_code == 404 and r.json() == {"detail": "job(s) 424242, 424243 not found"}, (kind, r.text)
    job = client.post("/api/jobs", json={"algorithm": "random", "population": 4, "iterations": 1, "duration": 0.5})
    assert job.status_code == 201, job.text
    r = client.get("/api/export/jobs.json", params={"jobs": f"{job.json()['id']},424242"})
    assert r.status_code == 404 and r.json() == {"detail": "job(s) 424242 not found"}
    assert [row["id"] for row in client.get("/api/export/jobs.json", params={"jobs": job.json()["id"]}).json()] == [
        job.json()["id"]]


def test_an_empty_csv_export_still_has_its_header(client):
    """docs/api.md: "CSV has a header row" — also when there are no rows yet (a queued job has no
    convergence or metrics): a spreadsheet or ``csv.DictReader`` gets the columns, not an empty file."""
    job = client.post("/api/jobs", json={"algorithm": "random", "population": 1000, "iterations": 600,
                                         "duration": 0.5, "label": "header check"}).json()
    assert client.post(f"/api/jobs/{job['id']}/cancel").json()["status"] == "cancelled"  # no metrics, ever
    whose = "job_id,label,algorithm,seed,tuning_scenario"  # every row names its run (issue 26)
    for kind, first in (("jobs", "id,experiment_id,label"), ("convergence", f"{whose},iteration,best_cost"),
                        ("metrics", f"{whose},scenario,wind,wind_seed,diverged,exit_reason,rmse")):
        body = client.get(f"/api/export/{kind}.csv", params={"jobs": job["id"]}).text
        lines = body.splitlines()
        assert lines and lines[0].startswith(first), (kind, body)
        columns = lines[0].split(",")
        assert len(columns) == len(set(columns))
        if kind == "jobs":
            assert len(lines) == 2
        elif kind == "metrics":
            assert len(lines) == 1, body
        else:
            json_rows = client.get(f"/api/export/{kind}.json", params={"jobs": job["id"]}).json()
            assert len(lines) == 1 + len(json_rows), (kind, body)


def test_huge_inputs_are_refused_and_not_echoed(client):
    r = client.post("/api/jobs", json={**TINY, "label": "x" * 100_000})
    assert r.status_code == 422 and len(r.content) < 2_000, len(r.content)
    r = client.post("/api/jobs", json={**TINY, "wind_seeds": list(range(5000))})
    assert r.status_code == 422 and len(r.content) < 2_000, len(r.content)
    limit = client.get("/api/meta").json()["limits"]["max_body_bytes"]
    r = client.post("/api/jobs", content=b" " * (limit + 1), headers=JSON)
    assert r.status_code == 413 and len(r.content) < 1_000

    def chunks():  # no Content-Length: the limit still holds on the bytes actually read
        for _ in range(limit // 65536 + 2):
            yield b" " * 65536

    r = client.post("/api/jobs", content=chunks(), headers=JSON)
    assert r.status_code == 413


def test_cross_site_writes_refused(server, client):
    job = client.post("/api/jobs", json={**TINY, "iterations": 2000, "population": 4}).json()
    foreign = [
        ({"Origin": "http://evil.example"}, 403),
        ({"Origin": "null"}, 403),
        ({"Origin": f"http://127.0.0.1:{server.port + 1}"}, 403),  # another port is another origin
        ({"Sec-Fetch-Site": "cross-site"}, 403),
        ({"Content-Type": "application/x-www-form-urlencoded"}, 415),  # what an HTML form sends
        ({"Content-Type": "text/plain"}, 415),
        ({"Content-Type": "multipart/form-data; boundary=x"}, 415),
    ]
    for headers, status in foreign:
        r = client.post(f"/api/jobs/{job['id']}/cancel", headers=headers)
        assert r.status_code == status, (headers, r.status_code, r.text)
        r = client.post("/api/jobs", content=b"population=4", headers={"Content-Type": "text/plain", **headers})
        assert r.status_code in (403, 415), headers
    assert client.get(f"/api/jobs/{job['id']}").json()["status"] in ("queued", "running")
    # the dashboard's own requests (same origin, JSON) pass
    same = {"Origin": server.url, "Sec-Fetch-Site": "same-origin"}
    r = client.post(f"/api/jobs/{job['id']}/cancel", headers=same)
    assert r.status_code == 200 and r.json()["status"] == "cancelled"
    assert client.post("/api/jobs", json=TINY, headers=same).status_code == 201
    # reads from anywhere are fine (no CORS headers are granted, so a foreign page cannot read them)
    assert client.get("/api/info", headers={"Origin": "http://evil.example"}).status_code == 200


def test_host_allow_list(server, client):
    for host in ("evil.example", f"evil.example:{server.port}", "127.0.0.1.nip.io"):
        r = client.get("/api/viewer/info", headers={"Host": host})
        assert r.status_code == 421, (host, r.status_code)
        assert "evil" not in r.headers.get("location", "")
    for host in (f"127.0.0.1:{server.port}", f"localhost:{server.port}", "[::1]", "10.1.2.3:80"):
        assert client.get("/api/info", headers={"Host": host}).status_code == 200, host


def test_allowed_host_option(tmp_path):
    with live_server(tmp_path, workers=1, extra_args=["--allowed-host", "quad.example"]) as srv, \
            httpx.Client(base_url=srv.url, timeout=30) as c:
        assert c.get("/api/info", headers={"Host": "quad.example:8000"}).status_code == 200
        assert c.get("/api/info", headers={"Host": "other.example"}).status_code == 421


def test_idle_connections_are_closed(server):
    """A connection that never completes its request head is closed by the header-read timeout."""
    with socket.create_connection(("127.0.0.1", server.port), timeout=30) as sock:
        sock.sendall(b"GET /api/info HTTP/1.1\r\nHost: 127.0.0.1\r\n")  # no blank line: head incomplete
        start = time.monotonic()
        assert sock.recv(1024) == b""  # closed by the server, without an answer
        assert 1.5 < time.monotonic() - start < 20


def test_connection_cap(server):
    """Past ``limit_concurrency`` open connections a request is answered 503 at once (not queued,
    not left hanging), and the service answers again once they close."""
    socks = [socket.create_connection(("127.0.0.1", server.port), timeout=30) for _ in range(CONNECTIONS)]
    try:
        r = httpx.get(f"{server.url}/api/info", timeout=10)
        assert r.status_code == 503, r.status_code
    finally:
        for sock in socks:
            sock.close()
    deadline = time.monotonic() + 20
    while httpx.get(f"{server.url}/api/info", timeout=10).status_code != 200:
        assert time.monotonic() < deadline, "the service did not answer again after the connections closed"
        time.sleep(0.05)


def test_405_names_the_allowed_methods_and_csv_is_documented(client):
    for method, path, allow in (("PUT", "/api/jobs", "GET, HEAD, POST"), ("POST", "/api/meta", "GET, HEAD"),
                                ("DELETE", "/api/jobs/1/cancel", "POST"),
                                ("PUT", "/api/jobs/1", "DELETE, GET, HEAD, PATCH")):
        r = client.request(method, path)
        assert r.status_code == 405 and r.headers.get("allow") == allow, (method, path, r.headers)
    paths = client.get("/openapi.json").json()["paths"]  # one media type per export operation
    assert set(paths["/api/export/jobs.csv"]["get"]["responses"]["200"]["content"]) == {"text/csv"}
    assert set(paths["/api/export/jobs.json"]["get"]["responses"]["200"]["content"]) == {"application/json"}
    assert client.get("/api/export/jobs.csv").headers["content-type"].startswith("text/csv")


def test_sse_data_is_strict_json():
    text = sse_json({"job_id": 1, "best_cost": float("nan"), "eta_s": float("inf"), "rows": [float("-inf"), 1.0]})
    assert json.loads(text, parse_constant=lambda c: pytest.fail(c)) == {
        "job_id": 1, "best_cost": None, "eta_s": None, "rows": [None, 1.0]}


def test_nothing_broken_was_stored(client):
    """After all of the above, every listing and export still answers with valid JSON."""
    for path in ("/api/jobs", "/api/experiments", "/api/export/jobs.json", "/api/export/metrics.json",
                 "/api/export/convergence.json", "/api/export/jobs.csv"):
        r = client.get(path)
        assert r.status_code == 200, (path, r.text)
        if path.endswith("json") or path == "/api/jobs":
            json.loads(r.text, parse_constant=lambda c, p=path: pytest.fail(f"bare {c} in {p}"))


def test_unwritable_data_folder_is_one_line_and_exit_2(tmp_path):
    import subprocess
    import sys

    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    proc = subprocess.run([sys.executable, "-m", "quadtune.cli", "serve", "--data-dir", str(blocker / "data"),
                           "--no-viewer", "--port", "1"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert lines[-1].startswith("quadtune: error: the data folder") and "Traceback" not in proc.stderr
