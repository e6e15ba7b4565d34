"""Faults below the API: a killed or stopped worker process, and writes the database refuses.

The worker tests run the real service and signal its real worker process; the job must finish
with exactly the gains and cost of an uninterrupted ``quadtune.tune`` (like tests/test_crash.py for
the server). The write-failure tests drive the manager over a real SQLite file whose size is
capped (SQLite's own "database or disk is full") or with a value the database refuses."""

from __future__ import annotations

import contextlib
import os
import signal
import sqlite3
from pathlib import Path

import httpx
import numpy as np
import pytest
from sqlalchemy import event

from quadtune import tune
from quadtune.jobs import JobManager, tune_kwargs
from quadtune.jobs.config import normalize_config
from quadtune.jobs.messages import Checkpoint, Done, Progress
from quadtune.store import open_store, sqlite_url
from quadtune.store import repository as repo
from tests.support.live_server import checkpoint_iteration, live_server, wait_job, wait_until

BODY = {"algorithm": "pso", "scenario": "step", "population": 20, "iterations": 800, "seed": 5}
ENV = {"QUADTUNE_CHECKPOINT_S": "0.2"}  # the default heartbeat (120 s) never fires in these tests
STOP_ENV = {**ENV, "QUADTUNE_HEARTBEAT_S": "4"}


def worker_pids(server_pid: int) -> list[int]:
    """The pool's worker processes: the server's children started by multiprocessing's spawn_main."""
    out = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            cmd = (entry / "cmdline").read_bytes()
        except (OSError, IndexError, ValueError):
            continue
        if ppid == server_pid and b"spawn_main" in cmd:
            out.append(int(entry.name))
    return out


def wait_checkpoint(db: Path, job_id: int, at_least: int, timeout: float = 60) -> None:
    wait_until(lambda: (checkpoint_iteration(db, job_id) or 0) >= at_least, timeout,
               f"job {job_id}'s checkpoint at iteration {at_least}")


def wait_new_worker(server_pid: int, old: int, timeout: float = 60) -> int:
    pids = wait_until(lambda: [p for p in worker_pids(server_pid) if p != old], timeout, "a fresh worker process",
                      poll_s=0.1)
    return pids[0]


def assert_same_as_uninterrupted(done: dict) -> None:
    ref = tune(**tune_kwargs(done["config"]))
    np.testing.assert_array_equal(np.asarray(done["gains"]), ref.gains)
    assert done["best_cost"] == ref.cost


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    with live_server(tmp_path_factory.mktemp("faults"), workers=1, env=ENV) as srv:
        yield srv


@pytest.mark.slow
def test_sigkilled_worker_resumes_from_checkpoint(server, client):
    db = server.data_dir / "quadtune.sqlite3"
    job = client.post("/api/jobs", json=BODY).json()
    wait_checkpoint(db, job["id"], 20)
    (pid,) = worker_pids(server.process.pid)
    os.kill(pid, signal.SIGKILL)
    done = wait_job(client, job["id"], timeout=240)
    assert done["status"] == "succeeded", done["error"]
    assert done["attempts"] == 2
    assert "resuming from iteration" in server.log() and f"job {job['id']}: its worker died" in server.log()
    conv = client.get(f"/api/jobs/{job['id']}/convergence").json()
    assert [r["iteration"] for r in conv] == list(range(BODY["iterations"]))  # no gap, no duplicate
    assert_same_as_uninterrupted(done)


@pytest.mark.slow
def test_stopped_worker_is_noticed_by_the_heartbeat(tmp_path):
    with live_server(tmp_path, workers=1, env=STOP_ENV) as server, \
            httpx.Client(base_url=server.url, timeout=30) as client:
        job = client.post("/api/jobs", json={**BODY, "seed": 6}).json()
        wait_checkpoint(tmp_path / "quadtune.sqlite3", job["id"], 20)
        (pid,) = worker_pids(server.process.pid)
        os.kill(pid, signal.SIGSTOP)
        try:
            done = wait_job(client, job["id"], timeout=240)
        finally:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGCONT)
        assert done["status"] == "succeeded", done["error"]
        assert done["attempts"] >= 2  # on a loaded machine an early stall can be taken for a hang too
        assert f"job {job['id']}: no word from its worker" in server.log()
        assert_same_as_uninterrupted(done)


@pytest.mark.slow
def test_worker_deaths_are_bounded(server, client):
    """Three starts, three deaths: the job fails saying so, and the next queued job runs."""
    db = server.data_dir / "quadtune.sqlite3"
    job = client.post("/api/jobs", json={**BODY, "iterations": 2000, "seed": 9}).json()
    after = client.post("/api/jobs", json={**BODY, "iterations": 3, "seed": 10}).json()
    pid = None
    for attempt in (1, 2, 3):
        wait_until(lambda: client.get(f"/api/jobs/{job['id']}").json()["attempts"] >= attempt, 60,  # noqa: B023
                   f"attempt {attempt} of job {job['id']}")
        pid = wait_new_worker(server.process.pid, pid) if pid else worker_pids(server.process.pid)[0]
        wait_checkpoint(db, job["id"], 1)
        os.kill(pid, signal.SIGKILL)
    failed = wait_job(client, job["id"], timeout=120)
    assert failed["status"] == "failed" and failed["attempts"] == 3
    assert "died" in failed["error"] and "3 attempts" in failed["error"]
    assert wait_job(client, after["id"], timeout=120)["status"] == "succeeded"


# -- failed writes: isolated per job --------------------------------------------------------------
def _store(tmp_path):
    engine, factory = open_store(sqlite_url(tmp_path))
    return engine, factory


def _running_jobs(factory, n: int) -> list[int]:
    cfg = normalize_config("random", ["step"], 4, 2, 0)
    with factory.begin() as s:
        for _ in range(n):
            repo.create_job(s, cfg, code_version="test")
    ids = []
    with factory.begin() as s:
        for _ in range(n):
            job, _ = repo.claim_next(s)
            ids.append(job.id)
    return ids


def _result(cost: float) -> dict:
    return {"gains": [1.0] * 18, "cost": cost, "evaluations": 8, "elapsed_s": 0.1}


def _row(i: int, cost: float = 1.0) -> Progress:
    return Progress(0, i, cost, cost, 4 * (i + 1), 0.01 * i)


def test_one_bad_message_does_not_roll_back_the_batch(tmp_path):
    """A NaN cost (NOT NULL refuses it) fails one job's result: that job ends ``failed`` with the
    reason; the other job in the same batch keeps its rows, checkpoint and success."""
    engine, factory = _store(tmp_path)
    a, b = _running_jobs(factory, 2)
    m = JobManager(factory, executor=None)  # type: ignore[arg-type] - only its message handling is used
    batch = [Progress(a, 0, 2.0, 2.0, 4, 0.01), Progress(b, 0, 3.0, 3.0, 4, 0.01), Checkpoint(b, 1, "{}"),
             Done(a, {**_result(float("nan")), "gains": [float("nan")] * 18}), Progress(b, 1, 2.5, 2.6, 8, 0.02),
             Done(b, _result(2.5))]
    m._handle(batch)
    with factory() as s:
        ja, jb = repo.get_job(s, a), repo.get_job(s, b)
        assert ja.status == "failed" and "could not be stored" in ja.error and "IntegrityError" in ja.error
        assert jb.status == "succeeded" and jb.best_cost == 2.5
        assert [r.iteration for r in repo.convergence(s, [b])] == [0, 1]
        assert [r.iteration for r in repo.convergence(s, [a])] == [0]  # a's own good row is kept too
    engine.dispose()


def test_disk_full_ends_the_job_failed_saying_so(tmp_path):
    """SQLite's own SQLITE_FULL, from a page cap: a result that needs new pages cannot be stored;
    the job is marked failed ("disk full ...") — an update in place still fits."""
    engine, factory = _store(tmp_path)
    (a,) = _running_jobs(factory, 1)
    with engine.connect() as con:
        pages = con.exec_driver_sql("PRAGMA page_count").scalar()

    @event.listens_for(engine, "connect")
    def _cap(dbapi_conn, _record):
        dbapi_conn.execute(f"PRAGMA max_page_count = {pages}")

    engine.dispose()  # new connections get the cap
    m = JobManager(factory, executor=None)  # type: ignore[arg-type]
    big = [("step", False, os.urandom(400_000))]
    m._handle([Done(a, _result(1.0), [], big)])
    with factory() as s:
        job = repo.get_job(s, a)
        assert job.status == "failed" and "disk full" in job.error, job.error
    engine.dispose()


def test_disk_full_on_submission_is_a_503_saying_so(tmp_path):
    from fastapi.testclient import TestClient

    from quadtune.api.app import create_app
    from quadtune.api.settings import Settings

    app = create_app(Settings(data_dir=tmp_path, viewer=False, workers=1, allowed_hosts=("testserver",)))
    engine = app.state.engine
    with engine.connect() as con:
        pages = con.exec_driver_sql("PRAGMA page_count").scalar()

    @event.listens_for(engine, "connect")
    def _cap(dbapi_conn, _record):
        dbapi_conn.execute(f"PRAGMA max_page_count = {pages}")

    engine.dispose()
    client = TestClient(app)  # no lifespan: no workers needed to submit
    body = {"algorithm": "random", "population": 4, "iterations": 1, "label": "x" * 200}
    for _ in range(300):
        r = client.post("/api/jobs", json=body)
        if r.status_code != 201:
            break
    assert r.status_code == 503 and "disk full" in r.json()["detail"], r.text


@pytest.mark.slow
def test_lost_wal_is_reported_on_start(tmp_path):
    """Delete the write-ahead log after a crash: the success it held is gone; the restart says so."""
    db = tmp_path / "quadtune.sqlite3"
    with live_server(tmp_path, workers=1, env=ENV) as srv, httpx.Client(base_url=srv.url, timeout=30) as c:
        job = c.post("/api/jobs", json={**BODY, "iterations": 150}).json()
        wait_checkpoint(db, job["id"], 5)
        con = sqlite3.connect(db, timeout=10)  # copy what is committed so far (the job: running) into the file
        try:
            con.execute("PRAGMA wal_checkpoint(PASSIVE)")
        finally:
            con.close()
        assert wait_job(c, job["id"], timeout=120)["status"] == "succeeded"
        srv.kill()
    for suffix in ("-wal", "-shm"):
        Path(f"{db}{suffix}").unlink(missing_ok=True)
    with live_server(tmp_path, workers=1, env=ENV) as srv:
        assert "the database has lost results it had committed" in srv.log()
        assert f"{job['id']} queued" in srv.log() or f"{job['id']} running" in srv.log()
