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


def test_a_taken_viewer_port_is_one_line_naming_it_and_the_option(tmp_path):
    """viser would silently move to the next port (links and a published container port would
    point at something else): ``quadtune serve`` refuses with exit status 2 and one line."""
    import socket
    import subprocess
    import sys

    from quadtune.errors import ConfigError
    from quadtune.viewer import MemoryViewerSource, start_viewer
    from tests.support.live_server import free_port

    with socket.socket() as held:
        held.bind(("127.0.0.1", 0))
        held.listen()
        port = held.getsockname()[1]
        r = subprocess.run([sys.executable, "-m", "quadtune.cli", "serve", "--host", "127.0.0.1",
                            "--port", str(free_port()), "--viser-port", str(port), "--data-dir", str(tmp_path / "d")],
                           capture_output=True, text=True, timeout=60)
        assert r.returncode == 2, r.stderr
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and f"port {port}" in lines[0] and "--viser-port" in lines[0], r.stderr
        with pytest.raises(ConfigError, match=f"port {port} .*--viser-port"):
            start_viewer(MemoryViewerSource(), port=port)
