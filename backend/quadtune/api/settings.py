"""Service settings: one pydantic-settings model for every ``QUADTUNE_*`` variable and every
``quadtune serve`` option (docs/service.md, "Settings", lists them all).

Precedence: a ``quadtune serve`` flag, else the environment variable, else the default. Every field
reads ``QUADTUNE_<FIELD>`` (``QUADTUNE_PORT``, ``QUADTUNE_WORKERS``...), except two that keep the
names they were first documented under: ``QUADTUNE_CHECKPOINT_S`` and ``QUADTUNE_HEADER_TIMEOUT_S``.
An empty variable counts as unset; ``QUADTUNE_ALLOWED_HOSTS`` is a comma list.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Annotated, Any

from pydantic import Field, field_validator
from pydantic_settings import BaseSettings, NoDecode, SettingsConfigDict

from quadtune.api.guards import MAX_BODY_BYTES, MAX_IN_FLIGHT
from quadtune.jobs.config import FLIGHT_SECONDS_MAX
from quadtune.rules import PORT_MAX, WORKERS_MAX
from quadtune.store import sqlite_url
from quadtune.store.db import REQUEST_THREADS


class Settings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="QUADTUNE_", populate_by_name=True, extra="ignore")

    data_dir: Path = Path("data")
    database_url: str | None = None  # default: SQLite file in data_dir
    workers: int = Field(default_factory=lambda: min(os.cpu_count() or 1, WORKERS_MAX), ge=1, le=WORKERS_MAX)
    host: str = "127.0.0.1"
    port: int = Field(8000, ge=1, le=PORT_MAX)
    viser_port: int = Field(8080, ge=1, le=PORT_MAX)
    viewer: bool = True
    api_token: str | None = None  # state-changing requests need it (Bearer or X-API-Token)
    checkpoint_every_s: float = Field(2.0, gt=0, validation_alias="QUADTUNE_CHECKPOINT_S")
    # front door and limits (docs/service.md, "Cross-site policy and limits")
    allowed_hosts: Annotated[tuple[str, ...], NoDecode] = ()
    max_body_bytes: int = MAX_BODY_BYTES
    flight_seconds_max: float = FLIGHT_SECONDS_MAX
    limit_concurrency: int = 1000  # open connections + tasks; more get a 503 (the fd limit is raised to fit)
    # load (docs/service.md, "Load"): threads serving requests (each may hold one database
    # connection; the pool is sized to them) and requests admitted at once (more: a fast 503)
    request_threads: int = Field(REQUEST_THREADS, ge=1, le=256)
    max_requests_in_flight: int = Field(MAX_IN_FLIGHT, ge=1)
    timeout_keep_alive_s: float = 5.0  # idle keep-alive connections close after this
    timeout_header_s: float = Field(  # a connection must have sent its request head by then
        10.0, gt=0, validation_alias="QUADTUNE_HEADER_TIMEOUT_S")
    # worker deaths and silence (docs/service.md, "Jobs and crash safety")
    max_attempts: int = Field(3, ge=1)
    heartbeat_s: float = Field(120.0, gt=0)  # QUADTUNE_HEARTBEAT_S
    lease_s: float = Field(30.0, gt=0)  # QUADTUNE_LEASE_S: a job's lease (several servers on one database)
    # accept a database that has handed out fewer ids than the data folder's records show (docs/service.md,
    # "Recovery"): new ids continue above the records' highest
    start_anew: bool = False
    frontend_dir: Path | None = None  # default: <repo>/frontend when present (an editable install)
    # a Dask scheduler (tcp://HOST:8786): jobs run on that cluster instead of the local pool
    dask_scheduler: str | None = None

    @field_validator("api_token", "dask_scheduler", "database_url", "frontend_dir", mode="before")
    @classmethod
    def _empty_is_unset(cls, value: Any) -> Any:
        return None if value == "" else value

    @field_validator("allowed_hosts", mode="before")
    @classmethod
    def _comma_list(cls, value: Any) -> Any:
        """``a,b`` from the environment; a list or tuple from code."""
        if isinstance(value, str):
            return tuple(h.strip() for h in value.split(",") if h.strip())
        return tuple(value)

    def url(self) -> str:
        return self.database_url or sqlite_url(self.data_dir)
