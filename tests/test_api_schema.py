"""The OpenAPI contract, machine-checked: schemathesis's coverage and fuzzing phases over every
operation except the SSE stream, against the real service (uvicorn on loopback, SQLite, a worker).

What one run covers, the same every run (seed 1, no time budget): all 26 operations; the coverage
phase's boundary and negative cases derived from each schema (~2,450 requests, most of them for the
POST bodies), then ``MAX_EXAMPLES`` fuzzed cases per operation and generation mode. No ``--max-time``:
with one, schemathesis repeats fuzzing until the budget is spent, so the old 75-s budget made this
test take 75 s whatever it covered, and what it covered depended on the machine's speed. Longer
fuzzing (300 s) once found two 500s in the viewer's ``jobs`` parser (pinned in test_viewer_scene);
a deliberate long fuzz is ``schemathesis run ... --max-time 300`` by hand.

No server error, no status code or content type the schema does not document, no response that
violates its schema, no schema-violating request accepted, and ``Allow`` on every 405. The service
runs with a flight-second cap of 40 (one 4 × 1 step job), so nothing it is made to queue runs for
more than a moment; whatever is still queued or running at the end is cancelled.

schemathesis runs as its own command line (``schemathesis run``): its pytest plugin does not follow
the pytest version here, and the CLI is what a user of the contract runs anyway.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import httpx
import pytest

from tests.support.contract import assert_described
from tests.support.live_server import live_server

CHECKS = ("not_a_server_error,status_code_conformance,content_type_conformance,response_schema_conformance,"
          "negative_data_rejection,unsupported_method")
MAX_EXAMPLES = 10  # per operation in the fuzzing phase; the coverage phase adds its boundary cases
TIMEOUT_S = 300  # a hang, not a budget: one pass takes ~40 s idle, ~70 s at load 4


@pytest.fixture(scope="module")
def service(tmp_path_factory):
    env = {"QUADTUNE_FLIGHT_SECONDS_MAX": "40"}
    with live_server(tmp_path_factory.mktemp("schema"), workers=1, env=env) as srv:
        with httpx.Client(base_url=srv.url, timeout=30) as c:  # a few rows to find by id
            for seed in (0, 1):
                assert c.post("/api/jobs", json={"algorithm": "random", "population": 4, "iterations": 1,
                                                 "seed": seed}).status_code == 201
        yield srv
        with httpx.Client(base_url=srv.url, timeout=30) as c:  # cancel whatever it queued, page by page
            for _ in range(100):
                pending = [j for status in ("queued", "running")
                           for j in c.get("/api/jobs", params={"status": status, "limit": 500}).json()["items"]]
                if not pending:
                    break
                for job in pending:
                    c.post(f"/api/jobs/{job['id']}/cancel")
            assert not pending, f"{len(pending)} jobs still queued or running"


@pytest.mark.slow
def test_api_contract(service, tmp_path):
    cmd = [str(Path(sys.executable).with_name("schemathesis")), "run", f"{service.url}/openapi.json",
           "--phases", "coverage,fuzzing", "--checks", CHECKS, "--max-examples", str(MAX_EXAMPLES),
           "--exclude-path", "/api/events", "--seed", "1", "--no-shrink", "--generation-database", "none",
           "--request-timeout", "30", "--workers", "1",
           "--continue-on-failure", "--report-dir", str(tmp_path)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT_S, cwd=tmp_path,  # its cache
                          env={"NO_COLOR": "1", "SCHEMATHESIS_TELEMETRY": "false", "PATH": "/usr/bin:/bin"})
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-20_000:] + "\n--- server log ---\n" + service.log()[-3000:]
    selected, tested = re.search(r"Selected: (\d+)/\d+", out), re.search(r"Tested: (\d+)", out)
    assert selected and tested and tested[1] == selected[1], out[-5000:]  # every operation, none skipped


def test_the_comparison_model_describes_compare():
    """``ComparisonPublic`` declares every key ``quadtune.comparison.compare`` returns, at every depth,
    over tuners of two set-ups, undefined metrics (None), a diverged flight (inf) and a NaN mean
    cost, and writes exactly that result back (non-finite numbers as null)."""
    from quadtune.api.models import ComparisonPublic
    from quadtune.comparison import JobOutcome, compare
    from quadtune.names import METRIC_FIELDS

    def flights(k: int, diverged: bool = False) -> tuple[dict, ...]:
        return tuple({"scenario": sc, "wind": w, "wind_seed": 1 if w else None, "diverged": diverged,
                      **{m: (None if "overshoot" in m else float("inf") if diverged else 0.1 * k + i)
                         for i, m in enumerate(METRIC_FIELDS)}}
                     for sc in ("step", "circle") for w in (False, True))

    outcomes = [JobOutcome(job_id=10 + k, algorithm=alg, tuning_scenario=setup, seed=k, cost=1.0 + k,
                           gains=(1.0,) * 18, evaluations=flights(k, diverged=k == 3),
                           best_history=(3.0, 2.0), mean_history=(float("nan"), 2.5), wall_s=0.5)
                for k, (alg, setup) in enumerate([("fpa", "step"), ("pso", "step"), ("fpa", "step"),
                                                  ("pso", "step"), ("fpa", "circle+wind"), ("pso", "circle+wind")])]
    cmp = compare(outcomes)
    assert cmp["pvalues"] and cmp["cost_pvalues"] and any(g["paper"] for g in cmp["groups"])
    assert_described(ComparisonPublic, cmp)
    assert_described(ComparisonPublic, compare([]))


OPERATION_IDS = {
    "get_info", "get_meta", "create_job", "list_jobs", "get_job", "update_job", "delete_job", "cancel_job",
    "retry_job", "get_job_convergence", "get_job_evaluations", "get_job_trajectory", "get_job_analysis",
    "create_robustness_study", "get_robustness_study", "list_experiments", "create_experiment", "get_experiment",
    "update_experiment", "delete_experiment", "get_experiment_comparison", "compare_jobs", "stream_events",
    "export_jobs_csv", "export_jobs_json", "export_convergence_csv", "export_convergence_json",
    "export_metrics_csv", "export_metrics_json", "get_viewer_info", "get_viewer_page", "export_viewer_playback"}


def _nodes(node):
    if isinstance(node, dict):
        yield node
        for v in node.values():
            yield from _nodes(v)
    elif isinstance(node, list):
        for v in node:
            yield from _nodes(v)


def test_the_schema_is_what_a_generator_needs(tmp_path):
    """What openapi-python-client needs to generate every operation typed (tests/test_client_generated
    generates one): short stable operation ids, named enums, shared $ref'd scenario specs, date-time
    timestamps, integer bounds on integers, one schema per media type, no inline error models."""
    from quadtune.api import Settings, create_app

    schema = create_app(Settings(data_dir=tmp_path, viewer=False)).openapi()
    ops = [(p, m, op) for p, item in schema["paths"].items() for m, op in item.items()]
    ids = [op["operationId"] for _, _, op in ops]
    assert len(ids) == len(set(ids)) and all(re.fullmatch(r"[a-z]+(_[a-z]+)*", i) for i in ids), ids
    assert OPERATION_IDS <= set(ids), OPERATION_IDS - set(ids)  # stable: a renamed one is missed here
    comps = schema["components"]["schemas"]
    assert comps["JobPublic"]["properties"]["status"] == {"$ref": "#/components/schemas/JobStatus"}
    assert comps["JobPublic"]["properties"]["algorithm"] == {"$ref": "#/components/schemas/Algorithm"}
    assert comps["JobStatus"]["enum"] == ["queued", "running", "succeeded", "failed", "cancelled"]
    assert comps["JobPublic"]["properties"]["created_at"]["anyOf"][0] == {"type": "string", "format": "date-time"}
    one, many = comps["JobCreate"]["properties"]["scenario"], comps["JobCreate"]["properties"]["scenarios"]
    refs = [b["$ref"].rsplit("/", 1)[1] for b in one["oneOf"]]
    assert refs == ["NamedScenario", "StepScenario", "CircleScenario", "LemniscateScenario", "HelixScenario",
                    "LissajousScenario", "WaypointsScenario"]
    assert many["anyOf"][0]["items"]["oneOf"] == one["oneOf"]  # shared by $ref: no two schemas of one name
    for node in _nodes(schema):
        if node.get("type") == "integer":
            assert all(isinstance(node[k], int) for k in ("minimum", "maximum") if k in node), node
    for path, _method, op in ops:
        for status, resp in op["responses"].items():
            content = resp.get("content", {})
            assert len(content) <= 1 or path == "/api/viewer/export", (path, status, list(content))
            if status != "200":  # every error is JSON, named by $ref
                for media, body in content.items():
                    assert media == "application/json" and "$ref" in body["schema"] or path == "/viewer", (
                        path, status, body)
    assert schema["paths"]["/viewer"]["get"]["responses"]["422"]["content"]["application/json"]["schema"] == {
        "$ref": "#/components/schemas/ValidationErrorPublic"}
