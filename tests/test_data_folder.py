"""One server per data folder, and a folder that knows its own history (issue 21, "Several servers,
one store"): a second server exits 2 naming the folder and the PID holding it; a database that
comes back empty or damaged is refused in one line; ids are never given twice, even after the
database is lost and started anew."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import httpx

from tests.support.live_server import free_port, live_server, wait_job

TINY = {"algorithm": "random", "scenario": "step", "population": 4, "iterations": 1, "seed": 0}


def _serve(data_dir: Path, env: dict | None = None) -> subprocess.CompletedProcess:
    """``quadtune serve`` expected to refuse at start (it would otherwise run until the timeout)."""
    cmd = [sys.executable, "-m", "quadtune.cli", "serve", "--host", "127.0.0.1", "--port", str(free_port()),
           "--data-dir", str(data_dir), "--workers", "1", "--no-viewer"]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120, env={**os.environ, **(env or {})})


def _one_line_exit_2(proc: subprocess.CompletedProcess) -> str:
    lines = [ln for ln in proc.stderr.splitlines() if ln.startswith("quadtune: error:")]
    assert proc.returncode == 2, (proc.returncode, proc.stderr[-2000:])
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr[-2000:]
    return lines[0]


def test_a_second_server_on_the_folder_exits_2_naming_it_and_the_holder(tmp_path):
    with live_server(tmp_path, workers=1) as srv:
        line = _one_line_exit_2(_serve(tmp_path))
        assert str(tmp_path.resolve()) in line and f"PID {srv.process.pid}" in line, line
        assert httpx.get(srv.url + "/api/info").status_code == 200  # the first one is untouched
        srv.kill()  # SIGKILL: the kernel drops the lock with the process
    with live_server(tmp_path, workers=1) as again:
        assert httpx.get(again.url + "/api/info").status_code == 200


def _two_jobs_then_stop(data_dir: Path) -> list[int]:
    with live_server(data_dir, workers=1) as srv, httpx.Client(base_url=srv.url, timeout=30) as c:
        ids = [c.post("/api/jobs", json={**TINY, "seed": k}).json()["id"] for k in range(2)]
        for i in ids:
            assert wait_job(c, i)["status"] == "succeeded"
        assert c.delete(f"/api/jobs/{ids[-1]}").status_code == 204  # the newest id is gone from the table
    return ids


def test_an_emptied_database_is_refused_and_a_new_one_never_reuses_ids(tmp_path):
    ids = _two_jobs_then_stop(tmp_path)
    db = tmp_path / "quadtune.sqlite3"
    for extra in ("-wal", "-shm"):
        Path(f"{db}{extra}").unlink(missing_ok=True)
    db.write_bytes(b"")  # a 0-byte database file: it used to start an empty service silently
    line = _one_line_exit_2(_serve(tmp_path))
    assert f"up to {ids[-1]}" in line and "QUADTUNE_START_ANEW" in line, line
    with live_server(tmp_path, workers=1, env={"QUADTUNE_START_ANEW": "1"}) as srv:
        with httpx.Client(base_url=srv.url, timeout=30) as c:
            assert c.get("/api/jobs").json()["total"] == 0
            new = c.post("/api/jobs", json=TINY).json()["id"]
    assert new == ids[-1] + 1, (new, ids)  # above every id the folder has seen, the deleted one too
    with live_server(tmp_path, workers=1) as srv:  # the new database is whole: it starts plainly
        assert httpx.get(srv.url + "/api/info").status_code == 200


def test_a_damaged_database_is_one_line_and_exit_2(tmp_path):
    _two_jobs_then_stop(tmp_path)
    db = tmp_path / "quadtune.sqlite3"
    data = bytearray(db.read_bytes())
    page = 4096
    assert len(data) > 4 * page
    for offset in range(page, len(data) - page, page):  # every page but the header's and the last
        data[offset:offset + page] = bytes([0xA5]) * page
    db.write_bytes(bytes(data))
    line = _one_line_exit_2(_serve(tmp_path))
    assert "damaged" in line and str(db.resolve()) in line, line


def test_a_succeeded_job_keeps_no_checkpoint(tmp_path):
    """The checkpoint exists to resume a running job; once the job succeeded it is deleted with the
    same commit (it was about 11 % of a paper-scale job's stored bytes)."""
    import sqlite3

    env = {"QUADTUNE_CHECKPOINT_S": "0.01"}
    with live_server(tmp_path, workers=1, env=env) as srv, httpx.Client(base_url=srv.url, timeout=30) as c:
        job = c.post("/api/jobs", json={**TINY, "algorithm": "pso", "population": 40, "iterations": 60}).json()
        assert wait_job(c, job["id"])["status"] == "succeeded"
        assert len(c.get(f"/api/jobs/{job['id']}/convergence").json()) == 60
    with sqlite3.connect(tmp_path / "quadtune.sqlite3") as db:
        assert db.execute("SELECT count(*) FROM checkpoints").fetchone() == (0,)
