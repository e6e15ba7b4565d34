"""With ``QUADTUNE_API_TOKEN`` set, state-changing requests need the token; reads stay open."""

from __future__ import annotations

import httpx

from tests.support.live_server import live_server

BODY = {"algorithm": "random", "scenario": "step", "population": 4, "iterations": 1, "seed": 0}


def test_token_guards_state_changes(tmp_path):
    with live_server(tmp_path, workers=1, env={"QUADTUNE_API_TOKEN": "s3cret"}) as srv, \
            httpx.Client(base_url=srv.url, timeout=30) as c:
        assert c.get("/api/info").json()["token_required"] is True
        assert c.post("/api/jobs", json=BODY).status_code == 401
        assert c.post("/api/jobs", json=BODY, headers={"Authorization": "Bearer wrong"}).status_code == 401
        assert c.post("/api/experiments", json={}).status_code == 401
        ok = c.post("/api/jobs", json=BODY, headers={"Authorization": "Bearer s3cret"})
        assert ok.status_code == 201
        job_id = ok.json()["id"]
        assert c.post(f"/api/jobs/{job_id}/cancel").status_code == 401
        assert c.delete(f"/api/jobs/{job_id}").status_code == 401
        assert c.post("/api/jobs", json=BODY, headers={"X-API-Token": "s3cret"}).status_code == 201
        assert c.get(f"/api/jobs/{job_id}").status_code == 200
        assert c.get("/api/jobs").json()["total"] == 2
