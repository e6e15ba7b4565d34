"""Engine and sessions: SQLite in WAL mode with a busy timeout by default, any SQLAlchemy URL else.

Only the service process writes (workers send their results back to it); transactions are short.
"""

from __future__ import annotations

from pathlib import Path

from sqlalchemy import Engine, create_engine, event
from sqlalchemy.orm import Session, sessionmaker

from quadtune.store.migrations import migrate

BUSY_TIMEOUT_MS = 10_000


def sqlite_url(data_dir: str | Path) -> str:
    path = Path(data_dir).resolve() / "quadtune.sqlite3"
    return f"sqlite:///{path}"


def make_engine(url: str) -> Engine:
    """An engine for ``url``; on SQLite: WAL, busy timeout, foreign keys, synchronous=NORMAL."""
    is_sqlite = url.startswith("sqlite")
    kwargs: dict = {}
    if is_sqlite:
        kwargs["connect_args"] = {"check_same_thread": False, "timeout": BUSY_TIMEOUT_MS / 1000}
    engine = create_engine(url, **kwargs)
    if is_sqlite:

        @event.listens_for(engine, "connect")
        def _pragmas(dbapi_conn, _record):  # DB-API connection
            cur = dbapi_conn.cursor()
            cur.execute("PRAGMA journal_mode=WAL")
            cur.execute(f"PRAGMA busy_timeout={BUSY_TIMEOUT_MS}")
            cur.execute("PRAGMA synchronous=NORMAL")
            cur.execute("PRAGMA foreign_keys=ON")
            cur.close()

    return engine


def open_store(url: str) -> tuple[Engine, sessionmaker[Session]]:
    """Engine + session factory, with the schema created or migrated to the current version."""
    engine = make_engine(url)
    with engine.begin() as conn:
        migrate(conn)
    return engine, sessionmaker(engine, expire_on_commit=False)
