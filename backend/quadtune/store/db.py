"""Engine and sessions: SQLite in WAL mode with a busy timeout by default, any SQLAlchemy URL else.

Only the service process writes (workers send their results back to it); transactions are short.
"""

from __future__ import annotations

from pathlib import Path

from sqlalchemy import Engine, create_engine, event, make_url
from sqlalchemy.exc import ArgumentError, DBAPIError
from sqlalchemy.orm import Session, sessionmaker

from quadtune.errors import ConfigError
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
    """Engine + session factory, with the schema created or migrated to the current version.

    A URL that does not parse, names a dialect or driver that is not installed, or a database that
    cannot be opened is a ``ConfigError`` naming the URL (password hidden): it is the user's
    ``--database-url`` / ``QUADTUNE_DATABASE_URL``, and SQLAlchemy's own errors are tracebacks."""
    shown = _shown(url)
    try:
        engine = make_engine(url)
    except (ArgumentError, ImportError) as exc:  # NoSuchModuleError is an ArgumentError
        raise ConfigError(f"database URL {shown}: {_first_line(exc)}") from None
    try:
        conn = engine.connect()
    except DBAPIError as exc:
        engine.dispose()
        raise ConfigError(f"cannot open the database {shown}: {_first_line(exc.orig or exc)}") from None
    with conn, conn.begin():
        migrate(conn)
    return engine, sessionmaker(engine, expire_on_commit=False)


def _shown(url: str) -> str:
    try:
        return make_url(url).render_as_string(hide_password=True)
    except ArgumentError:
        return repr(url)


def _first_line(exc: BaseException) -> str:
    return (str(exc).strip().splitlines() or [type(exc).__name__])[0]
