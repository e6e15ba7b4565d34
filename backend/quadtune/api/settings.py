"""Service settings: where the data lives, how many workers, the token. From CLI args and env."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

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
    frontend_dir: Path | None = field(  # default: <repo>/frontend when present (an editable install)
        default_factory=lambda: Path(os.environ["QUADTUNE_FRONTEND_DIR"]) if os.environ.get("QUADTUNE_FRONTEND_DIR")
        else None)

    def url(self) -> str:
        return self.database_url or sqlite_url(self.data_dir)
