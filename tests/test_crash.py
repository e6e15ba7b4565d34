"""Crash safety: SIGKILL the service mid-job, start it again on the same data folder, and the job
finishes with exactly the gains and cost of an uninterrupted ``quadtune.tune`` with the same seed."""

from __future__ import annotations

import signal
import sqlite3

import httpx
import numpy as np
import pytest

from quadtune import tune
from quadtune.jobs import tune_kwargs
from tests.support.live_server import STOP_TIMEOUT_S, checkpoint_iteration, live_server, wait_job, wait_until

BODY = {"algorithm": "fpa", "scenario": "step", "population": 40, "iterations": 500, "seed": 7}


def test_sigkill_mid_job_then_resume_is_exact(tmp_path):
    env = {"QUADTUNE_CHECKPOINT_S": "0.3"}
    db = tmp_path / "quadtune.sqlite3"
    with live_server(tmp_path, workers=1, env=env) as srv:
        c = httpx.Client(base_url=srv.url, timeout=30)
        job = c.post("/api/jobs", json=BODY).json()
        queued = c.post("/api/jobs", json={**BODY, "iterations": 5, "seed": 8}).json()  # waits behind it
        wait_until(lambda: (checkpoint_iteration(db, job["id"]) or 0) >= 30, 60, "a checkpoint at iteration 30")
        killed_at = c.get(f"/api/jobs/{job['id']}").json()
        assert killed_at["status"] == "running" and killed_at["iteration"] < BODY["iterations"], killed_at
        srv.kill()  # SIGKILL the service and its workers: no chance to checkpoint
        c.close()
    ckpt_it = checkpoint_iteration(db, job["id"])
    assert ckpt_it is not None and 30 <= ckpt_it < BODY["iterations"]

    with live_server(tmp_path, workers=1, env=env) as srv, httpx.Client(base_url=srv.url, timeout=30) as c:
        done, other = wait_job(c, job["id"]), wait_job(c, queued["id"])
        assert done["status"] == "succeeded" and other["status"] == "succeeded", (done, other)
        assert done["attempts"] == 2  # resumed, not started again as a new job
        assert c.get("/api/jobs").json()["total"] == 2
        conv = c.get(f"/api/jobs/{job['id']}/convergence").json()

    reference = tune(**tune_kwargs(done["config"]))
    assert done["best_cost"] == reference.cost  # exactly
    assert np.array_equal(np.array(done["gains"]), reference.gains)
    assert [r["iteration"] for r in conv] == list(range(BODY["iterations"]))  # none lost, none duplicated
    assert [r["best_cost"] for r in conv] == reference.best_history
    assert [r["mean_cost"] for r in conv] == reference.mean_history


def test_sigterm_checkpoints_and_requeues(tmp_path):
    """Graceful shutdown on SIGTERM (``docker stop``, systemd): the process exits 0, the running job
    checkpoints, goes back to the queue, and a restart finishes it exactly as an uninterrupted run."""
    body = {**BODY, "seed": 9, "iterations": 1000}  # pruned FPA at 40 × 1000 outlasts the poll under load
    with live_server(tmp_path, workers=1) as srv, httpx.Client(base_url=srv.url, timeout=30) as c:
        job = c.post("/api/jobs", json=body).json()
        wait_until(lambda: (c.get(f"/api/jobs/{job['id']}").json()["iteration"] or 0) >= 20, 60, "iteration 20")
    # the context manager sent SIGTERM and waited: a completed graceful stop is exit status 0 (-15 before
    # c599e64; a stop past STOP_TIMEOUT_S is SIGKILLed: -9)
    assert srv.process.returncode == 0 and "Application shutdown complete" in srv.log(), srv.log()
    status, it = _job_row(tmp_path / "quadtune.sqlite3", job["id"])
    ckpt = checkpoint_iteration(tmp_path / "quadtune.sqlite3", job["id"])
    assert status == "queued" and ckpt is not None and ckpt >= 20 and ckpt == it
    with live_server(tmp_path, workers=1) as srv, httpx.Client(base_url=srv.url, timeout=30) as c:
        done = wait_job(c, job["id"])
        assert done["status"] == "succeeded", done
    reference = tune(**tune_kwargs(done["config"]))
    assert done["best_cost"] == reference.cost and np.array_equal(np.array(done["gains"]), reference.gains)


def _job_row(db, job_id: int) -> tuple[str, int | None]:
    """A job's status and iteration, read from the service's SQLite file read-only."""
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    try:
        return con.execute("SELECT status, iteration FROM jobs WHERE id = ?", (job_id,)).fetchone()
    finally:
        con.close()


@pytest.mark.parametrize("sig", [signal.SIGINT], ids=["SIGINT"])
def test_graceful_stop_exits_0_after_handing_the_job_back(tmp_path, sig):
    """Ctrl-C (SIGINT): ``quadtune serve`` shuts down gracefully, the running job goes back to the
    queue with its checkpoint, and only then does the process exit, with status 0 (uvicorn re-raises
    the signal after its shutdown). SIGTERM, the same path, is
    ``test_sigterm_checkpoints_and_requeues`` (live_server's exit sends it; it also checks the resume),
    so it is not run twice here (a server start and a job, ~11 s under load 4).

    A dashboard's open ``/api/events`` stream ends at the stop instead of holding it until uvicorn's
    graceful timeout cancels it (3 s per stop, in every restart the browser tests make)."""
    body = {**BODY, "seed": 11, "iterations": 1000}  # minutes of work: still running when the signal comes
    with live_server(tmp_path, workers=1) as srv, httpx.Client(base_url=srv.url, timeout=30) as c, \
            c.stream("GET", "/api/events") as events:
        lines = events.iter_lines()
        assert next(lines) == ": connected"
        job = c.post("/api/jobs", json=body).json()
        wait_until(lambda: (c.get(f"/api/jobs/{job['id']}").json()["iteration"] or 0) >= 1, 60, "a running job")
        srv.process.send_signal(sig)
        list(lines)  # the server ends the stream (a hang is the client's 30-s read timeout)
        code = srv.process.wait(timeout=STOP_TIMEOUT_S)
    assert code == 0 and "Application shutdown complete" in srv.log(), (code, srv.log()[-3000:])
    assert "timeout graceful shutdown exceeded" not in srv.log(), srv.log()[-3000:]
    status, it = _job_row(tmp_path / "quadtune.sqlite3", job["id"])
    ckpt = checkpoint_iteration(tmp_path / "quadtune.sqlite3", job["id"])
    assert status == "queued" and ckpt is not None and ckpt == it >= 1, (status, it, ckpt)
