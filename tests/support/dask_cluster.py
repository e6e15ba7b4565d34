"""A real Dask cluster on 127.0.0.1 for the tests: ``dask scheduler`` and ``dask worker`` processes
started with Dask's own CLI from this environment, each in its own process group so that a test can
SIGKILL a worker together with its nanny, and teardown kills whatever is left."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

from tests.support.live_server import free_port

DASK = Path(sys.executable).with_name("dask")
START_TIMEOUT_S = 60.0


def _start(args: list[str], log_path: Path, env: dict | None = None) -> subprocess.Popen:
    log = open(log_path, "ab")  # the child keeps it; closed with the process
    try:
        return subprocess.Popen([str(DASK), *args], stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
                                env={**os.environ, "PYTHONUNBUFFERED": "1", **(env or {})})
    finally:
        log.close()


def _kill_group(proc: subprocess.Popen) -> None:
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(proc.pid, signal.SIGKILL)
    with contextlib.suppress(subprocess.TimeoutExpired):
        proc.wait(timeout=10)


@dataclass
class DaskCluster:
    address: str
    folder: Path
    scheduler: subprocess.Popen | None = None
    workers: dict[str, subprocess.Popen] = field(default_factory=dict)
    port: int = 0

    def start_scheduler(self, *, wait: bool = True) -> None:
        """Start ``dask scheduler`` on the cluster's port; ``wait``: until it answers with no workers
        (False when workers already started will connect as soon as it answers)."""
        self.scheduler = _start(["scheduler", "--host", "127.0.0.1", "--port", str(self.port),
                                 "--dashboard-address", "127.0.0.1:0", "--no-show"], self.folder / "scheduler.log")
        if wait:
            self.wait_workers(0)

    def stop_scheduler(self) -> None:
        if self.scheduler is not None:
            _kill_group(self.scheduler)
            self.scheduler = None

    def start_worker(self, name: str) -> None:
        """A plain ``dask worker`` (with its nanny), one thread. Its scratch space is in the
        cluster's folder, not the ``dask-scratch-space`` that every Dask process on the machine shares."""
        self.workers[name] = _start(["worker", self.address, "--name", name, "--nthreads", "1", "--host", "127.0.0.1",
                                     "--dashboard-address", "127.0.0.1:0", "--death-timeout", "120",
                                     "--local-directory", str(self.folder / f"scratch-{name}")],
                                    self.folder / f"worker-{name}.log")

    def kill_worker(self, name: str) -> None:
        """SIGKILL the worker and its nanny (the whole process group): no goodbye to the scheduler."""
        _kill_group(self.workers.pop(name))

    def client(self):
        from distributed import Client

        return Client(self.address, timeout=20, set_as_default=False)

    def wait_workers(self, n: int, timeout: float = START_TIMEOUT_S) -> None:
        """Until the scheduler answers and has exactly ``n`` workers."""
        deadline = time.monotonic() + timeout
        last: object = None
        while time.monotonic() < deadline:
            try:
                with self.client() as c:
                    while time.monotonic() < deadline:
                        got = len(c.scheduler_info(n_workers=-1)["workers"])
                        if got == n:
                            return
                        last = got
                        time.sleep(0.1)
            except OSError as exc:
                last = exc
            time.sleep(0.2)
        raise TimeoutError(f"Dask cluster at {self.address} has not {n} workers after {timeout} s ({last})")

    def worker_running(self, key_part: str) -> str | None:
        """The name of the worker processing a task whose key contains ``key_part``."""
        with self.client() as c:
            names = {a: w["name"] for a, w in c.scheduler_info(n_workers=-1)["workers"].items()}
            for addr, keys in c.processing().items():
                if any(key_part in str(k) for k in keys):
                    return str(names.get(addr))
        return None

    def worker_pid(self, name: str) -> int:
        """The process id of worker ``name``'s worker process (the child of its nanny)."""
        with self.client() as c:
            address = next(a for a, w in c.scheduler_info(n_workers=-1)["workers"].items() if w["name"] == name)
            return int(c.run(os.getpid, workers=[address])[address])

    def close(self) -> None:
        for name in list(self.workers):
            self.kill_worker(name)
        self.stop_scheduler()


@contextlib.contextmanager
def dask_cluster(folder: Path, n_workers: int = 2) -> Iterator[DaskCluster]:
    folder.mkdir(parents=True, exist_ok=True)
    port = free_port()
    cluster = DaskCluster(f"tcp://127.0.0.1:{port}", folder, port=port)
    try:
        cluster.start_scheduler()
        for i in range(n_workers):
            cluster.start_worker(f"w{i}")
        cluster.wait_workers(n_workers)
        yield cluster
    finally:
        cluster.close()
