"""The real service with its viewer on: `quadtune serve` starts viser, reports its port, and the
dashboard's link, embed and export endpoints work against the store's trajectories."""

from __future__ import annotations

import re

import httpx
import pytest

from tests.support.live_server import live_server, wait_job


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    with live_server(tmp_path_factory.mktemp("viewer-service"), workers=1, viewer=True) as srv:
        with httpx.Client(base_url=srv.url, timeout=30) as client:
            yield srv, client


def test_service_runs_the_viewer_over_its_store(served):
    srv, client = served
    info = client.get("/api/info").json()
    assert info["viser_url"] and re.fullmatch(r"http://127\.0\.0\.1:\d+", info["viser_url"])
    page = httpx.get(info["viser_url"] + "/", timeout=10)
    assert page.status_code == 200 and "<html" in page.text.lower()  # viser's own client

    job = client.post("/api/jobs", json={"algorithm": "pso", "scenario": "step", "population": 12,
                                         "iterations": 4, "seed": 1}).json()
    assert wait_job(client, job["id"])["status"] == "succeeded"

    port = info["viser_url"].rsplit(":", 1)[1]
    link = client.get("/viewer", params={"jobs": job["id"], "scenario": "lemniscate", "wind": 1})
    assert link.status_code == 200
    assert f'"port": {port}' in link.text and f'"/select/{job["id"]}/lemniscate/1"' in link.text

    embed = client.get("/api/viewer/info", params={"job": job["id"], "scenario": "circle", "wind": 0}).json()
    assert embed["enabled"] and embed["embed_url"].endswith(f"/select/{job['id']}/circle/0")

    html = client.get("/api/viewer/export", params={"job": job["id"], "scenario": "circle", "wind": 0,
                                                    "format": "html"})
    assert html.status_code == 200 and "<html" in html.text.lower()
    missing = client.get("/api/viewer/export", params={"job": 999, "scenario": "circle", "wind": 0})
    assert missing.status_code == 404 and "job 999 not found" in missing.json()["detail"]
    # a selection with an unknown id among known ones: REST answers 404 naming only that one
    both = {"jobs": f"{job['id']},999", "scenario": "circle", "wind": 0}
    for path in ("/api/viewer/info", "/api/viewer/export"):
        r = client.get(path, params=both)
        assert r.status_code == 404 and r.json()["detail"].startswith("job 999 not found"), (path, r.text)
    page = client.get("/viewer", params=both)  # the page shows the job it has and names the other
    assert page.status_code == 200 and "not found: job 999" in page.text
