"""The SQLite (or any SQLAlchemy) store of experiments, jobs and their results."""

from quadtune.store.db import make_engine, open_store, sqlite_url
from quadtune.store.migrations import head_revision, migrate

__all__ = ["head_revision", "make_engine", "migrate", "open_store", "sqlite_url"]
