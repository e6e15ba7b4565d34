"""The service on a real PostgreSQL server (issue 21, "PostgreSQL tested for real"): started by the
tests in a temporary folder as the unprivileged ``postgres`` user (tests/support/postgres.py), and
skipped only where PostgreSQL cannot run here (the reason is the skip message).

Jobs end to end, a SIGKILL mid-job resumed to the exact result, and a crowd of readers."""

from __future__ import annotations

import asyncio

import httpx
import numpy as np
import pytest

from tests.support.live_server import live_server, wait_job, wait_until
from tests.support.postgres import available, postgres_server
from tests.test_load import READERS, SECONDS, _crowd

pytestmark = pytest.mark.skipif(available() is not None, reason=str(available()))
BODY = {"algorithm": "fpa", "scenario": "step", "population": 40, "iterations": 300, "seed": 7}


@pytest.fixture(scope="module")
def database_url():
    with postgres_server() as url:
        yield url


def _pg(url: str) -> list[str]:
    return ["--database-url", url]


def test_jobs_then_sigkill_resume_is_exact_on_postgres(tmp_path, database_url):
    from quadtune import tune
    from quadtune.jobs import tune_kwargs

    env = {"QUADTUNE_CHECKPOINT_S": "0.3", "QUADTUNE_LEASE_S": "2"}  # the dead server's lease lapses in 2 s
    with live_server(tmp_path / "a", workers=1, env=env, extra_args=_pg(database_url)) as srv:
        c = httpx.Client(base_url=srv.url, timeout=30)
        tiny = c.post("/api/jobs", json={**BODY, "algorithm": "random", "iterations": 2}).json()
        assert wait_job(c, tiny["id"])["status"] == "succeeded"
        assert c.get("/api/export/jobs.csv").status_code == 200
        job = c.post("/api/jobs", json=BODY).json()
        wait_until(lambda: (c.get(f"/api/jobs/{job['id']}").json()["iteration"] or 0) >= 40, 90, "iteration 40")
        srv.kill()  # SIGKILL the service and its workers
        c.close()
    with live_server(tmp_path / "b", workers=1, env=env, extra_args=_pg(database_url)) as srv, \
            httpx.Client(base_url=srv.url, timeout=30) as c:
        done = wait_job(c, job["id"], timeout=180)
        assert done["status"] == "succeeded" and done["attempts"] == 2, done
        conv = c.get(f"/api/jobs/{job['id']}/convergence").json()
    reference = tune(**tune_kwargs(done["config"]))
    assert done["best_cost"] == reference.cost and np.array_equal(np.array(done["gains"]), reference.gains)
    assert [r["iteration"] for r in conv] == list(range(BODY["iterations"]))
    assert [r["best_cost"] for r in conv] == reference.best_history


def test_two_servers_share_one_database_each_job_runs_once(tmp_path, database_url):
    """Server B starts while A runs a job: B leaves it alone (A's lease is live) and runs the next
    one itself; A is SIGKILLed: once its lease lapses, B takes the job over and resumes it from the
    checkpoint to the result of an uninterrupted run."""
    import time

    from quadtune import tune
    from quadtune.jobs import tune_kwargs

    lease = 2.0
    env = {"QUADTUNE_CHECKPOINT_S": "0.3", "QUADTUNE_LEASE_S": str(lease)}
    # 30-s circle flights: the job outlasts B's start and the lease periods below even on an idle machine
    body = {**BODY, "scenario": "circle", "seed": 11, "iterations": 1500}
    a = live_server(tmp_path / "a", workers=1, env=env, extra_args=_pg(database_url))
    srv_a = a.__enter__()
    try:
        ca = httpx.Client(base_url=srv_a.url, timeout=30)
        job = ca.post("/api/jobs", json=body).json()
        wait_until(lambda: (ca.get(f"/api/jobs/{job['id']}").json()["iteration"] or 0) >= 20, 90, "iteration 20")
        with live_server(tmp_path / "b", workers=1, env=env, extra_args=_pg(database_url)) as srv_b, \
                httpx.Client(base_url=srv_b.url, timeout=30) as cb:
            other = cb.post("/api/jobs", json={**body, "algorithm": "random", "iterations": 3}).json()
            assert wait_job(cb, other["id"])["attempts"] == 1
            # several lease periods with both servers up: A renews, B must not take the job
            time.sleep(3 * lease)
            live = cb.get(f"/api/jobs/{job['id']}").json()
            assert live["status"] == "running" and live["attempts"] == 1, live
            assert "requeued" not in srv_b.log() and "took over" not in srv_b.log()
            srv_a.kill()  # SIGKILL: A's lease stops being renewed
            ca.close()
            done = wait_job(cb, job["id"], timeout=240)
            notes = [ln for ln in srv_b.log().splitlines() if "quadtune" in ln and "GET /" not in ln]
            assert "took over 1 job(s)" in srv_b.log(), (done, notes[-10:])
            conv = cb.get(f"/api/jobs/{job['id']}/convergence").json()
    finally:
        a.__exit__(None, None, None)
    assert done["status"] == "succeeded" and done["attempts"] == 2, done
    reference = tune(**tune_kwargs(done["config"]))
    assert done["best_cost"] == reference.cost and np.array_equal(np.array(done["gains"]), reference.gains)
    assert [r["iteration"] for r in conv] == list(range(body["iterations"]))
    assert [r["best_cost"] for r in conv] == reference.best_history


def test_a_crowd_of_readers_on_postgres(tmp_path, database_url):
    with live_server(tmp_path, workers=1, extra_args=_pg(database_url)) as srv, \
            httpx.Client(base_url=srv.url, timeout=30) as c:
        job = c.post("/api/jobs", json={**BODY, "algorithm": "random", "iterations": 2, "seed": 1}).json()
        assert wait_job(c, job["id"])["status"] == "succeeded"
        paths = ["/api/jobs", f"/api/jobs/{job['id']}", "/api/info", f"/api/jobs/{job['id']}/convergence"]
        out = asyncio.run(_crowd(srv.url, paths, READERS, SECONDS))
        assert out["errors"] == [] and set(out["status"]) <= {200, 503}, (out["errors"][:3], out["status"])
        # answers, not only refusals; how many is a benchmark figure (experiments/load_bench.py): an
        # idle CI machine answered 66 and shed 1,012 with a fast 503 in the test's seconds
        assert out["status"].get(200, 0) > 0, out["status"]
        # no unhandled exception; on PostgreSQL an admitted request can still wait out the pool's 5-s
        # checkout (32 connections for 64 admitted requests) and is then shed with a logged 503
        assert "Traceback" not in srv.log()
