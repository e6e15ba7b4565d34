"""Service settings: where the data lives, how many workers, the token. From CLI args and env."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from quadtune.api.guards import MAX_BODY_BYTES
from quadtune.jobs.config import FLIGHT_SECONDS_MAX
from quadtune.store import sqlite_url


@dataclass
class Settings:
    data_dir: Path = Path("data")
    database_url: str | None = None  # default: SQLite file in data_dir
    workers: int = field(default_factory=lambda: os.cpu_count() or 1)
    host: str = "127.0.0.1"
    port: int = 8000
    viser_port: int = 8080
    viewer: bool = True
    api_token: str | None = field(default_factory=lambda: os.environ.get("QUADTUNE_API_TOKEN") or None)
    checkpoint_every_s: float = field(
        default_factory=lambda: float(os.environ.get("QUADTUNE_CHECKPOINT_S", "2.0")))
    # front door and limits (docs/service.md, "Cross-site policy and limits")
    allowed_hosts: tuple[str, ...] = field(default_factory=lambda: tuple(
        h for h in os.environ.get("QUADTUNE_ALLOWED_HOSTS", "").split(",") if h.strip()))
    max_body_bytes: int = MAX_BODY_BYTES
    flight_seconds_max: float = field(default_factory=lambda: float(
        os.environ.get("QUADTUNE_FLIGHT_SECONDS_MAX", FLIGHT_SECONDS_MAX)))
    limit_concurrency: int = 1000  # open connections + tasks; more get a 503 (the fd limit is raised to fit)
    timeout_keep_alive_s: float = 5.0  # idle keep-alive connections close after this
    timeout_header_s: float = field(  # a connection must have sent its request head by then
        default_factory=lambda: float(os.environ.get("QUADTUNE_HEADER_TIMEOUT_S", "10")))
    frontend_dir: Path | None = field(  # default: <repo>/frontend when present (an editable install)
        default_factory=lambda: Path(os.environ["QUADTUNE_FRONTEND_DIR"]) if os.environ.get("QUADTUNE_FRONTEND_DIR")
        else None)

    # a Dask scheduler (tcp://HOST:8786): jobs run on that cluster instead of the local pool
    dask_scheduler: str | None = field(default_factory=lambda: os.environ.get("QUADTUNE_DASK_SCHEDULER") or None)

    def url(self) -> str:
        return self.database_url or sqlite_url(self.data_dir)
