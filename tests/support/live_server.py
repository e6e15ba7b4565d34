"""Start the real ``quadtune serve`` as a subprocess on loopback and wait until it answers.

Tests talk to it over HTTP exactly as a user would: real uvicorn, real SQLite file in ``data_dir``,
real worker processes. Used by the service, dashboard and viewer tests.
"""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import sqlite3
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import httpx

START_TIMEOUT_S = 90.0  # the first numba compile of a fresh cache can take ~20 s on 2 cores
STOP_TIMEOUT_S = 20.0


def free_port() -> int:
    """A TCP port free on 127.0.0.1 right now (the OS picks it)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@dataclass
class LiveServer:
    url: str
    viser_url: str | None
    process: subprocess.Popen
    data_dir: Path
    port: int
    log_path: Path

    def log(self) -> str:
        """The server's combined stdout/stderr so far (for assertion messages)."""
        try:
            return self.log_path.read_text(errors="replace")
        except OSError:
            return ""

    def kill(self) -> None:
        """SIGKILL the whole server (its process group: uvicorn and the worker processes)."""
        with contextlib.suppress(ProcessLookupError):
            os.killpg(self.process.pid, signal.SIGKILL)
        self.process.wait(timeout=STOP_TIMEOUT_S)


def _wait_ready(url: str, proc: subprocess.Popen, log_path: Path, timeout: float) -> dict:
    deadline = time.monotonic() + timeout
    last: Exception | None = None
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"quadtune serve exited with {proc.returncode}:\n{log_path.read_text(errors='replace')}")
        try:
            r = httpx.get(f"{url}/api/info", timeout=2.0)
            if r.status_code == 200:
                return r.json()
        except httpx.HTTPError as exc:
            last = exc
        time.sleep(0.2)
    log = log_path.read_text(errors="replace")
    raise TimeoutError(f"quadtune serve did not answer within {timeout} s ({last}):\n{log}")


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is not None:
        return
    with contextlib.suppress(ProcessLookupError):
        proc.send_signal(signal.SIGTERM)
    try:
        proc.wait(timeout=STOP_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=STOP_TIMEOUT_S)
    # reap any worker left behind in the group
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(proc.pid, signal.SIGKILL)


@contextlib.contextmanager
def live_server(
    data_dir: Path,
    *,
    workers: int = 1,
    viewer: bool = False,
    env: dict | None = None,
    port: int | None = None,
    extra_args: list[str] | tuple[str, ...] = (),
    viser_port: int | None = None,
) -> Iterator[LiveServer]:
    """Run ``quadtune serve`` on 127.0.0.1 with its data in ``data_dir``; SIGTERM it on exit.
    A fixed ``port`` and ``viser_port`` let a test start the service again where it was."""
    data_dir = Path(data_dir)
    data_dir.mkdir(parents=True, exist_ok=True)
    port = port or free_port()
    cmd = [
        sys.executable, "-m", "quadtune.cli", "serve",
        "--host", "127.0.0.1", "--port", str(port), "--data-dir", str(data_dir),
        "--workers", str(workers), "--viser-port", str(viser_port or free_port()),
    ]
    if not viewer:
        cmd.append("--no-viewer")
    cmd.extend(extra_args)
    full_env = {**os.environ, "PYTHONUNBUFFERED": "1", **(env or {})}
    log_path = data_dir / f"server-{port}.log"
    log = open(log_path, "ab")  # closed below
    proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=full_env, start_new_session=True)
    url = f"http://127.0.0.1:{port}"
    try:
        info = _wait_ready(url, proc, log_path, START_TIMEOUT_S)
        yield LiveServer(url, info.get("viser_url"), proc, data_dir, port, log_path)
    finally:
        _stop(proc)
        log.close()


FINISHED = frozenset({"succeeded", "failed", "cancelled"})


def wait_job(client: httpx.Client, job_id: int, statuses=FINISHED, timeout: float = 90.0) -> dict:
    """Poll ``GET /api/jobs/{id}`` until its status is one of ``statuses``; the job object."""
    deadline = time.monotonic() + timeout
    while True:
        job = client.get(f"/api/jobs/{job_id}").json()
        if job["status"] in statuses:
            return job
        if time.monotonic() > deadline:
            raise AssertionError(f"job {job_id} still {job['status']} after {timeout} s")
        time.sleep(0.1)


def wait_until(cond: Callable[[], object], timeout: float, what: str, poll_s: float = 0.05) -> object:
    """Poll ``cond`` until it returns something truthy (returned), or fail naming ``what``."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        got = cond()
        if got:
            return got
        time.sleep(poll_s)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


def checkpoint_iteration(db: Path | str, job_id: int) -> int | None:
    """The iteration of a job's stored checkpoint, read from the service's SQLite file read-only."""
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=5)
    try:
        row = con.execute("SELECT iteration FROM checkpoints WHERE job_id = ?", (job_id,)).fetchone()
    finally:
        con.close()
    return None if row is None else row[0]
